#include "pbdwood/io/vtu_writer.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "pbdwood/io/vtk_appended.hpp"

namespace pbdwood {

using namespace vtk_xml;

void write_fracture_vtu(const std::filesystem::path& file, const FractureMesh& mesh,
                        const Eigen::Matrix3Xd& points, const std::vector<VtpArray>& cell_data) {
  const int cells = mesh.cells();
  if (points.cols() != mesh.vertex_count())
    throw std::invalid_argument("write_fracture_vtu: " + std::to_string(points.cols()) +
                                " points for a mesh of " + std::to_string(mesh.vertex_count()) +
                                " vertices");
  for (const VtpArray& a : cell_data)
    if (a.name.empty() || a.values.cols() != cells || a.values.rows() < 1)
      throw std::invalid_argument(
          "write_fracture_vtu: cell data '" + a.name + "' is " + std::to_string(a.values.rows()) +
          " x " + std::to_string(a.values.cols()) + ", expected k x " + std::to_string(cells));

  std::vector<std::int64_t> connectivity(static_cast<std::size_t>(mesh.vertex_count()));
  for (std::size_t v = 0; v < connectivity.size(); ++v)
    connectivity[v] = static_cast<std::int64_t>(v);
  std::vector<std::int64_t> offsets(cells), faces, face_offsets(cells), cell_id(cells);
  std::vector<unsigned char> types(cells, kVtkPolyhedron);
  faces.reserve(static_cast<std::size_t>(cells) + 4 * mesh.triangles.cols());
  for (int i = 0; i < cells; ++i) {
    offsets[i] = mesh.vertex_offsets[i + 1];
    cell_id[i] = i;
    faces.push_back(mesh.triangle_offsets[i + 1] - mesh.triangle_offsets[i]);
    for (int t = mesh.triangle_offsets[i]; t < mesh.triangle_offsets[i + 1]; ++t) {
      faces.push_back(3);
      for (int k = 0; k < 3; ++k) faces.push_back(mesh.triangles(k, t));
    }
    face_offsets[i] = static_cast<std::int64_t>(faces.size());
  }

  std::ostringstream xml;
  AppendedLayout layout;
  const char* in = "        ";
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
      << kByteOrder
      << "\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\""
      << points.cols() << "\" NumberOfCells=\"" << cells << "\">\n      <CellData>\n";
  layout.array(xml, in, "Int64", "cell_id", 1, cell_id.data(),
               cell_id.size() * sizeof(std::int64_t));
  for (const VtpArray& a : cell_data)
    layout.array(xml, in, "Float64", a.name, a.values.rows(), a.values.data(),
                 static_cast<std::uint64_t>(a.values.size()) * sizeof(double));
  xml << "      </CellData>\n      <Points>\n";
  layout.array(xml, in, "Float64", "Points", 3, points.data(),
               static_cast<std::uint64_t>(points.size()) * sizeof(double));
  xml << "      </Points>\n      <Cells>\n";
  layout.array(xml, in, "Int64", "connectivity", 1, connectivity.data(),
               connectivity.size() * sizeof(std::int64_t));
  layout.array(xml, in, "Int64", "offsets", 1, offsets.data(),
               offsets.size() * sizeof(std::int64_t));
  layout.array(xml, in, "UInt8", "types", 1, types.data(), types.size());
  layout.array(xml, in, "Int64", "faces", 1, faces.data(), faces.size() * sizeof(std::int64_t));
  layout.array(xml, in, "Int64", "faceoffsets", 1, face_offsets.data(),
               face_offsets.size() * sizeof(std::int64_t));
  xml << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n "
         "  _";

  layout.write_file(file, xml.str());
}

void write_surface_vtu(const std::filesystem::path& file, const FractureMesh& mesh,
                       const Eigen::Matrix3Xd& points, const std::vector<FaceState>& faces) {
  if (points.cols() != mesh.vertex_count() ||
      faces.size() != static_cast<std::size_t>(mesh.triangle_count()))
    throw std::invalid_argument("write_surface_vtu: " + std::to_string(points.cols()) +
                                " points and " + std::to_string(faces.size()) +
                                " face states for a mesh of " +
                                std::to_string(mesh.vertex_count()) + " vertices and " +
                                std::to_string(mesh.triangle_count()) + " triangles");
  std::vector<std::int64_t> connectivity, offsets, cell_id;
  std::vector<double> crack;
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const FaceState f = faces[static_cast<std::size_t>(t)];
    if (f == face_inside) continue;
    for (int k = 0; k < 3; ++k) connectivity.push_back(mesh.triangles(k, t));
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    cell_id.push_back(mesh.triangle_cell[static_cast<std::size_t>(t)]);
    crack.push_back(f == face_crack ? 1.0 : 0.0);
  }
  const std::vector<unsigned char> types(offsets.size(), kVtkTriangle);

  std::ostringstream xml;
  AppendedLayout layout;
  const char* in = "        ";
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
      << kByteOrder
      << "\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\""
      << points.cols() << "\" NumberOfCells=\"" << offsets.size() << "\">\n      <CellData>\n";
  layout.array(xml, in, "Int64", "cell_id", 1, cell_id.data(),
               cell_id.size() * sizeof(std::int64_t));
  layout.array(xml, in, "Float64", "crack", 1, crack.data(), crack.size() * sizeof(double));
  xml << "      </CellData>\n      <Points>\n";
  layout.array(xml, in, "Float64", "Points", 3, points.data(),
               static_cast<std::uint64_t>(points.size()) * sizeof(double));
  xml << "      </Points>\n      <Cells>\n";
  layout.array(xml, in, "Int64", "connectivity", 1, connectivity.data(),
               connectivity.size() * sizeof(std::int64_t));
  layout.array(xml, in, "Int64", "offsets", 1, offsets.data(),
               offsets.size() * sizeof(std::int64_t));
  layout.array(xml, in, "UInt8", "types", 1, types.data(), types.size());
  xml << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n "
         "  _";
  layout.write_file(file, xml.str());
}

}  // namespace pbdwood
