#include "wood/fibre_file.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "wood/scene.hpp"

namespace wood {

namespace {

/// The columns of a sampled field as read, before the checks.
struct RawSamples {
  std::vector<double> x, L, R;  ///< 3 per sample
  std::vector<int> line;        ///< the file line of each sample (VTK: of its position)
  bool has_R = false;
};

class Reader {
 public:
  Reader(const std::filesystem::path& file, std::string where)
      : m_file(file), m_where(std::move(where) + file.string()) {}
  [[noreturn]] void fail(const std::string& problem, int line = 0) const {
    throw SceneError(m_where + (line > 0 ? " line " + std::to_string(line) : "") + ": " + problem);
  }
  /// A finite number, or a failure naming the line and the text.
  double number(const std::string& text, int line, const std::string& what) const {
    const char* begin = text.c_str();
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (text.empty() || end != begin + text.size())
      fail(what + ": '" + text + "' is not a number", line);
    if (!std::isfinite(v)) fail(what + ": " + text + " is not finite", line);
    return v;
  }
  const std::filesystem::path& file() const { return m_file; }

 private:
  std::filesystem::path m_file;
  std::string m_where;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

RawSamples read_csv(const Reader& r, std::istream& in) {
  std::string text;
  int line = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, text)) {
    ++line;
    text = trim(text);
    if (text.empty() || text[0] == '#') continue;
    std::stringstream s(text);
    for (std::string name; std::getline(s, name, ',');) header.push_back(trim(name));
  }
  if (header.empty()) r.fail("has no header row (x, y, z, Lx, Ly, Lz, optionally Rx, Ry, Rz)");
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < header.size(); ++c) column.emplace(header[c], c);
  const char* required[] = {"x", "y", "z", "Lx", "Ly", "Lz"};
  for (const char* name : required)
    if (!column.count(name)) r.fail(std::string("the header has no column '") + name + "'", line);
  RawSamples raw;
  const int radial = column.count("Rx") + column.count("Ry") + column.count("Rz");
  if (radial != 0 && radial != 3) r.fail("the header names some of Rx, Ry, Rz but not all", line);
  raw.has_R = radial == 3;
  std::vector<std::string> fields;
  while (std::getline(in, text)) {
    ++line;
    text = trim(text);
    if (text.empty() || text[0] == '#') continue;
    fields.clear();
    std::stringstream s(text);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(trim(f));
    if (!text.empty() && text.back() == ',') fields.push_back("");
    if (fields.size() != header.size())
      r.fail("has " + std::to_string(fields.size()) + " fields, the header " +
                 std::to_string(header.size()),
             line);
    auto read = [&](std::vector<double>& to, const char* a, const char* b, const char* c) {
      for (const char* name : {a, b, c})
        to.push_back(r.number(fields[column.at(name)], line, name));
    };
    read(raw.x, "x", "y", "z");
    read(raw.L, "Lx", "Ly", "Lz");
    if (raw.has_R) read(raw.R, "Rx", "Ry", "Rz");
    raw.line.push_back(line);
  }
  return raw;
}

/// The tokens of a legacy VTK file, line by line (the format is whitespace separated, but some
/// keywords' optional arguments end at the line's end).
class VtkTokens {
 public:
  VtkTokens(const Reader& r, std::istream& in) : m_r(r) {
    std::string text;
    while (std::getline(in, text)) {
      std::vector<std::string> tokens;
      std::istringstream s(text);
      for (std::string t; s >> t;) tokens.push_back(t);
      m_lines.push_back(std::move(tokens));
    }
  }
  bool done() {
    skip_blank();
    return m_line >= m_lines.size();
  }
  /// The file line of the next token (the three header lines come before the tokens).
  int line() const { return static_cast<int>(m_line) + 4; }
  /// The next token, across lines.
  std::string next(const std::string& what) {
    skip_blank();
    if (m_line >= m_lines.size()) m_r.fail("ends where " + what + " was expected");
    return m_lines[m_line][m_token++];
  }
  /// The rest of the current line's tokens.
  std::vector<std::string> rest_of_line() {
    std::vector<std::string> out;
    if (m_line < m_lines.size())
      out.assign(m_lines[m_line].begin() + static_cast<std::ptrdiff_t>(m_token),
                 m_lines[m_line].end());
    ++m_line;
    m_token = 0;
    return out;
  }
  /// Skips lines up to and including the next blank one (a METADATA block).
  void skip_block() {
    ++m_line;
    m_token = 0;
    while (m_line < m_lines.size() && !m_lines[m_line].empty()) ++m_line;
  }
  std::size_t count(const std::string& what) {
    const int at = line();
    const double v = m_r.number(next(what), at, what);
    if (v < 0 || v != std::floor(v) || v > 1e9) m_r.fail(what + " must be a count", at);
    return static_cast<std::size_t>(v);
  }
  void numbers(std::size_t n, const std::string& what, std::vector<double>* into,
               std::vector<int>* lines = nullptr) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::string t = next(what);
      const int at = line();
      const double v = m_r.number(t, at, what);
      if (into) into->push_back(v);
      if (lines && i % 3 == 0) lines->push_back(at);
    }
  }

 private:
  void skip_blank() {
    while (m_line < m_lines.size() && m_token >= m_lines[m_line].size()) {
      ++m_line;
      m_token = 0;
    }
  }
  const Reader& m_r;
  std::vector<std::vector<std::string>> m_lines;
  std::size_t m_line = 0, m_token = 0;
};

RawSamples read_vtk(const Reader& r, std::istream& in) {
  std::string version, title, encoding;
  std::getline(in, version);
  std::getline(in, title);
  std::getline(in, encoding);
  if (version.rfind("# vtk DataFile", 0) != 0)
    r.fail("is not a legacy VTK file (no '# vtk DataFile' header)", 1);
  if (trim(encoding) != "ASCII")
    r.fail("is '" + trim(encoding) + "' VTK; only ASCII legacy VTK is read", 3);
  VtkTokens tok(r, in);
  RawSamples raw;
  std::vector<double> L, R;
  std::size_t points = 0, attribute_count = 0;
  bool have_points = false, point_data = false;
  const auto take = [&](const std::string& name, std::size_t components, std::size_t tuples,
                        int line) {
    std::vector<double>* into = nullptr;
    if (point_data && components == 3 && (name == "L" || name == "R")) into = name == "L" ? &L : &R;
    if (into && !into->empty()) r.fail("a second point array '" + name + "'", line);
    tok.numbers(components * tuples, "the values of '" + name + "'", into);
  };
  while (!tok.done()) {
    const int line = tok.line();
    std::string key = tok.next("a section");
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char c) { return std::toupper(c); });
    if (key == "DATASET") {
      const std::string type = tok.next("the dataset type");
      if (type == "STRUCTURED_POINTS" || type == "RECTILINEAR_GRID")
        r.fail("DATASET " + type + " gives no point list; save the points explicitly (POLYDATA, " +
                   "UNSTRUCTURED_GRID or STRUCTURED_GRID)",
               line);
    } else if (key == "POINTS") {
      points = tok.count("the number of points");
      tok.rest_of_line();
      tok.numbers(3 * points, "a point coordinate", &raw.x, &raw.line);
      have_points = true;
    } else if (key == "DIMENSIONS") {
      tok.rest_of_line();
    } else if (key == "VERTICES" || key == "LINES" || key == "POLYGONS" ||
               key == "TRIANGLE_STRIPS" || key == "CELLS") {
      const std::size_t n = tok.count("the number of cells"), size = tok.count("the list size");
      tok.rest_of_line();
      std::string peek = tok.next("the cells");
      if (peek == "OFFSETS") {  // the 5.1 layout: offsets, then connectivity
        tok.rest_of_line();
        tok.numbers(n, "an offset", nullptr);
        if (tok.next("CONNECTIVITY") != "CONNECTIVITY")
          r.fail("OFFSETS without CONNECTIVITY", line);
        tok.rest_of_line();
        tok.numbers(size, "a connectivity entry", nullptr);
      } else {
        r.number(peek, tok.line(), "a cell entry");
        tok.numbers(size - 1, "a cell entry", nullptr);
      }
    } else if (key == "CELL_TYPES") {
      tok.numbers(tok.count("the number of cell types"), "a cell type", nullptr);
    } else if (key == "METADATA") {
      tok.skip_block();
    } else if (key == "POINT_DATA" || key == "CELL_DATA") {
      point_data = key == "POINT_DATA";
      attribute_count = tok.count("the number of values");
      if (point_data && attribute_count != points)
        r.fail("POINT_DATA " + std::to_string(attribute_count) + " but " + std::to_string(points) +
                   " points",
               line);
    } else if (key == "VECTORS" || key == "NORMALS") {
      const std::string name = tok.next("the array name");
      tok.rest_of_line();
      take(name, 3, attribute_count, line);
    } else if (key == "TENSORS") {
      const std::string name = tok.next("the array name");
      tok.rest_of_line();
      take(name, 9, attribute_count, line);
    } else if (key == "SCALARS") {
      const std::string name = tok.next("the array name");
      const std::vector<std::string> args = tok.rest_of_line();
      const std::size_t components =
          args.size() >= 2 ? static_cast<std::size_t>(r.number(args[1], line, "components")) : 1;
      if (tok.next("LOOKUP_TABLE") != "LOOKUP_TABLE") r.fail("SCALARS without LOOKUP_TABLE", line);
      tok.rest_of_line();
      take(name, components, attribute_count, line);
    } else if (key == "COLOR_SCALARS") {
      const std::string name = tok.next("the array name");
      take(name, tok.count("the number of values"), attribute_count, line);
    } else if (key == "TEXTURE_COORDINATES") {
      const std::string name = tok.next("the array name");
      const std::size_t dim = tok.count("the dimension");
      tok.rest_of_line();
      take(name, dim, attribute_count, line);
    } else if (key == "LOOKUP_TABLE") {
      tok.next("the table name");
      tok.numbers(4 * tok.count("the table size"), "a table entry", nullptr);
    } else if (key == "FIELD") {
      tok.next("the field name");
      const std::size_t arrays = tok.count("the number of arrays");
      tok.rest_of_line();
      for (std::size_t a = 0; a < arrays; ++a) {
        const std::string name = tok.next("an array name");
        if (name == "METADATA") {
          tok.skip_block();
          --a;
          continue;
        }
        const std::size_t components = tok.count("the components"),
                          tuples = tok.count("the tuples");
        tok.rest_of_line();
        if (point_data && tuples != attribute_count)
          r.fail("FIELD array '" + name + "' has " + std::to_string(tuples) + " tuples, not " +
                     std::to_string(attribute_count),
                 line);
        take(name, components, tuples, line);
      }
    } else {
      r.fail("unknown section '" + key + "'", line);
    }
  }
  if (!have_points) r.fail("has no POINTS");
  if (L.empty()) r.fail("has no point data vectors named 'L' (the grain)");
  raw.L = std::move(L);
  raw.has_R = !R.empty();
  raw.R = std::move(R);
  return raw;
}

}  // namespace

std::shared_ptr<const FibreSamples> read_fibre_file(const std::filesystem::path& file,
                                                    const FibreFileOptions& options,
                                                    const std::string& where) {
  const Reader r(file, where);
  std::ifstream in(file);
  if (!in) r.fail("cannot be read");
  // Samples are read whole into memory; a file beyond this is not a fibre field (and a special
  // file such as /proc/kcore reports an absurd size).
  constexpr std::uintmax_t kLargest = std::uintmax_t{1} << 30;
  std::error_code ec;
  if (const auto bytes = std::filesystem::file_size(file, ec); !ec && bytes > kLargest)
    r.fail("is " + std::to_string(bytes) + " bytes, more than the 1 GiB a fibre file may have");
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  RawSamples raw;
  if (ext == ".csv")
    raw = read_csv(r, in);
  else if (ext == ".vtk")
    raw = read_vtk(r, in);
  else
    r.fail("unknown extension '" + ext + "' (.csv or legacy .vtk)");
  const Eigen::Index n = static_cast<Eigen::Index>(raw.line.size());
  if (n == 0) r.fail("holds no samples");
  if (raw.has_R && options.radial_reference)
    r.fail("holds R, and fibers.R gives another; remove one of them");
  if (!raw.has_R && !options.radial_reference)
    r.fail("has no R (Rx, Ry, Rz or a point array R), and fibers.R gives no reference direction");
  Eigen::Matrix3Xd x(3, n), L(3, n), R(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int line = raw.line[i];
    x.col(i) = options.scale * Eigen::Vector3d(raw.x.data() + 3 * i);
    const Eigen::Vector3d l(raw.L.data() + 3 * i);
    if (!(l.norm() > 0)) r.fail("L is zero", line);
    L.col(i) = l.normalized();
    Eigen::Vector3d rr =
        raw.has_R ? Eigen::Vector3d(raw.R.data() + 3 * i) : *options.radial_reference;
    if (!(rr.norm() > 0)) r.fail("R is zero", line);
    rr.normalize();
    const double c = std::abs(rr.dot(L.col(i)));
    if (raw.has_R && c > kFibreFrameCosine) {
      std::ostringstream s;
      s << "R is not normal to L (|L.R| = " << c << " after normalisation, at most "
        << kFibreFrameCosine << ")";
      r.fail(s.str(), line);
    }
    if (!raw.has_R && c > 1 - 1e-6)
      r.fail("L lies along fibers.R, so no radial direction follows from it", line);
    R.col(i) = rr;
  }
  return std::make_shared<const FibreSamples>(std::move(x), std::move(L), std::move(R));
}

}  // namespace wood
