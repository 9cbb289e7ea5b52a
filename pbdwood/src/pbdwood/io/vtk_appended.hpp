#pragma once
// What the VTK XML writers share (vtk_writer.cpp, vtu_writer.cpp): the byte order, XML escaping
// and the layout of raw appended data (vtk_writer.hpp describes the format).
#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbdwood/io/vtk_writer.hpp"

namespace pbdwood::vtk_xml {

static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "VTK XML files declare either little- or big-endian data");
inline constexpr const char* kByteOrder =
    std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";

/// The byte count that precedes every block of appended data (header_type="UInt64").
using BlockHeader = std::uint64_t;

inline std::string xml_escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// One block of the AppendedData section: `bytes` bytes from `data`.
struct Block {
  const void* data;
  std::uint64_t bytes;
};

/// Lays out the appended blocks and writes the DataArray elements that point into them.
class AppendedLayout {
 public:
  void array(std::ostream& xml, const char* indent, const char* type, const std::string& name,
             long components, const void* data, std::uint64_t bytes) {
    xml << indent << "<DataArray type=\"" << type << "\" Name=\"" << xml_escaped(name)
        << "\" NumberOfComponents=\"" << components << "\" format=\"appended\" offset=\""
        << m_offset << "\"/>\n";
    m_blocks.push_back({data, bytes});
    m_offset += sizeof(BlockHeader) + bytes;
  }
  void cells(std::ostream& xml, const char* element, const VtpCells& c) {
    xml << "      <" << element << ">\n";
    array(xml, "        ", "Int64", "connectivity", 1, c.connectivity.data(),
          c.connectivity.size() * sizeof(std::int64_t));
    array(xml, "        ", "Int64", "offsets", 1, c.offsets.data(),
          c.offsets.size() * sizeof(std::int64_t));
    xml << "      </" << element << ">\n";
  }
  /// Writes the header `xml` (ending where the appended data begins, after the "_"), the blocks
  /// and the closing tags to `file`. Throws std::runtime_error naming the file if it cannot.
  void write_file(const std::filesystem::path& file, const std::string& xml) const {
    std::ofstream out(file, std::ios::binary);
    out << xml;
    write_blocks(out);
    out << "\n  </AppendedData>\n</VTKFile>\n";
    out.close();
    if (!out) throw std::runtime_error(file.string() + ": cannot write");
  }
  void write_blocks(std::ostream& out) const {
    for (const Block& b : m_blocks) {
      const BlockHeader header = b.bytes;
      out.write(reinterpret_cast<const char*>(&header), sizeof header);
      if (b.bytes > 0)
        out.write(static_cast<const char*>(b.data), static_cast<std::streamsize>(b.bytes));
    }
  }

 private:
  std::vector<Block> m_blocks;
  std::uint64_t m_offset = 0;
};

}  // namespace pbdwood::vtk_xml
