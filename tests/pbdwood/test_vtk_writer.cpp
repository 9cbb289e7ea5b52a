// The .vtp and .pvd writer (pbdwood/io/vtk_writer.hpp) read back independently: the XML head is
// parsed with expat, the appended raw data is read at the offsets the head gives, as VTK's
// reader does (it, too, parses the XML only up to the AppendedData section).
#include <expat.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbdwood/io/vtk_writer.hpp"
#include "pbdwood/io/vtu_writer.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/voronoi_fracture_mesh.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/crack_surface.hpp"
#include "pbdwood/solver/fracture.hpp"
#include "pbdwood/solver/group_failure.hpp"
#include "pbdwood/solver/skinning.hpp"
#include "pbdwood/solver/solver.hpp"
#include "scene_fixtures.hpp"
#include "wood/failure_criterion.hpp"

namespace {

namespace fs = std::filesystem;

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string parent;  ///< name of the enclosing element
};

/// Every element of `xml` in document order. Fails the test on malformed XML.
std::vector<Element> parse_xml(const std::string& xml) {
  struct State {
    std::vector<Element> elements;
    std::vector<std::string> stack;
  } state;
  XML_Parser parser = XML_ParserCreate(nullptr);
  XML_SetUserData(parser, &state);
  XML_SetElementHandler(
      parser,
      [](void* data, const XML_Char* name, const XML_Char** attributes) {
        auto& s = *static_cast<State*>(data);
        Element e{name, {}, s.stack.empty() ? "" : s.stack.back()};
        for (int i = 0; attributes[i]; i += 2) e.attributes[attributes[i]] = attributes[i + 1];
        s.elements.push_back(std::move(e));
        s.stack.push_back(name);
      },
      [](void* data, const XML_Char*) { static_cast<State*>(data)->stack.pop_back(); });
  const bool ok = XML_Parse(parser, xml.data(), static_cast<int>(xml.size()), 1) == XML_STATUS_OK;
  EXPECT_TRUE(ok) << XML_ErrorString(XML_GetErrorCode(parser)) << " at line "
                  << XML_GetCurrentLineNumber(parser);
  XML_ParserFree(parser);
  return state.elements;
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A .vtp split as VTK's reader splits it: the XML up to the AppendedData section (closed here so
/// that it parses) and the raw bytes after its '_' marker.
struct VtpFile {
  std::vector<Element> elements;
  std::string appended;

  explicit VtpFile(const fs::path& file) {
    const std::string text = read_file(file);
    const std::string open = "<AppendedData encoding=\"raw\">";
    const std::size_t at = text.find(open);
    EXPECT_NE(at, std::string::npos) << "no raw AppendedData section";
    const std::size_t marker = text.find('_', at + open.size());
    EXPECT_NE(marker, std::string::npos);
    EXPECT_EQ(text.find_first_not_of(" \n", at + open.size()), marker) << "only blanks before _";
    elements = parse_xml(text.substr(0, at) + open + "</AppendedData></VTKFile>");
    const std::string close = "\n  </AppendedData>\n</VTKFile>\n";
    EXPECT_EQ(text.substr(text.size() - close.size()), close);
    appended = text.substr(marker + 1, text.size() - close.size() - marker - 1);
  }

  const Element& find(const std::string& name, const std::string& parent,
                      const std::string& array_name = "") const {
    for (const Element& e : elements)
      if (e.name == name && e.parent == parent &&
          (array_name.empty() || e.attributes.at("Name") == array_name))
        return e;
    throw std::runtime_error("no element " + name + " in " + parent + " named " + array_name);
  }

  /// The values of a DataArray: its block's UInt64 byte count, then that many bytes of T.
  template <class T>
  std::vector<T> values(const Element& array) const {
    const std::size_t offset = std::stoull(array.attributes.at("offset"));
    std::uint64_t bytes = 0;
    EXPECT_LE(offset + sizeof bytes, appended.size());
    std::memcpy(&bytes, appended.data() + offset, sizeof bytes);
    EXPECT_EQ(bytes % sizeof(T), 0u);
    EXPECT_LE(offset + sizeof bytes + bytes, appended.size());
    std::vector<T> v(bytes / sizeof(T));
    if (bytes > 0) std::memcpy(v.data(), appended.data() + offset + sizeof bytes, bytes);
    return v;
  }
};

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("pbdwood_vtk_writer_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

/// Four points, each a vertex, and two polylines (0-1-2 and 3-1), with two point arrays.
pbdwood::VtpPolyData tiny() {
  pbdwood::VtpPolyData d;
  d.points.resize(3, 4);
  d.points << 0.0, 1.0, 2.5, -1e-300, 0.1, 0.2, 0.3, 1e300, -7.0, 0.0, 1.0 / 3.0, 4.0;
  for (std::int64_t i = 0; i < 4; ++i) d.verts.add({&i, 1});
  d.lines.add(std::vector<std::int64_t>{0, 1, 2});
  d.lines.add(std::vector<std::int64_t>{3, 1});
  Eigen::MatrixXd u(3, 4), m(1, 4);
  u << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12;
  m << 0.5, 0.0, 2.0, 1.0 / 7.0;
  d.point_data.push_back({"displacement", u});
  d.point_data.push_back({"mass & <weight>", m});  // written escaped, read back as given
  return d;
}

TEST(VtkWriter, TinyPolyDataReadsBackExactly) {
  const pbdwood::VtpPolyData d = tiny();
  const fs::path file = temp_dir() / "tiny.vtp";
  pbdwood::write_vtp(file, d);
  const VtpFile f(file);

  const Element& root = f.find("VTKFile", "");
  EXPECT_EQ(root.attributes.at("type"), "PolyData");
  EXPECT_EQ(root.attributes.at("version"), "1.0");
  EXPECT_EQ(root.attributes.at("header_type"), "UInt64");
  EXPECT_EQ(root.attributes.at("byte_order"),
            std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian");
  const Element& piece = f.find("Piece", "PolyData");
  EXPECT_EQ(piece.attributes.at("NumberOfPoints"), "4");
  EXPECT_EQ(piece.attributes.at("NumberOfVerts"), "4");
  EXPECT_EQ(piece.attributes.at("NumberOfLines"), "2");
  EXPECT_EQ(piece.attributes.at("NumberOfStrips"), "0");
  EXPECT_EQ(piece.attributes.at("NumberOfPolys"), "0");

  // Point data in the order given, Float64, with their component counts; values bit for bit.
  std::vector<std::string> names;
  for (const Element& e : f.elements)
    if (e.name == "DataArray" && e.parent == "PointData") names.push_back(e.attributes.at("Name"));
  EXPECT_EQ(names, (std::vector<std::string>{"displacement", "mass & <weight>"}));
  for (const pbdwood::VtpArray& a : d.point_data) {
    const Element& e = f.find("DataArray", "PointData", a.name);
    EXPECT_EQ(e.attributes.at("type"), "Float64");
    EXPECT_EQ(e.attributes.at("format"), "appended");
    EXPECT_EQ(std::stol(e.attributes.at("NumberOfComponents")), a.values.rows());
    const std::vector<double> v = f.values<double>(e);
    EXPECT_EQ(v, std::vector<double>(a.values.data(), a.values.data() + a.values.size())) << a.name;
  }
  const Element& points = f.find("DataArray", "Points");
  EXPECT_EQ(points.attributes.at("type"), "Float64");
  EXPECT_EQ(points.attributes.at("NumberOfComponents"), "3");
  EXPECT_EQ(f.values<double>(points),
            std::vector<double>(d.points.data(), d.points.data() + d.points.size()));

  for (const char* cells : {"Verts", "Lines"}) {
    const Element& c = f.find("DataArray", cells, "connectivity");
    const Element& o = f.find("DataArray", cells, "offsets");
    EXPECT_EQ(c.attributes.at("type"), "Int64");
    EXPECT_EQ(o.attributes.at("type"), "Int64");
    const pbdwood::VtpCells& expected = std::string(cells) == "Verts" ? d.verts : d.lines;
    EXPECT_EQ(f.values<std::int64_t>(c), expected.connectivity) << cells;
    EXPECT_EQ(f.values<std::int64_t>(o), expected.offsets) << cells;
  }
  EXPECT_EQ(f.values<std::int64_t>(f.find("DataArray", "Lines", "offsets")),
            (std::vector<std::int64_t>{3, 5}));

  // The blocks tile the section: the last one ends where the closing text begins.
  std::size_t end = 0;
  for (const Element& e : f.elements)
    if (e.name == "DataArray") {
      const std::size_t offset = std::stoull(e.attributes.at("offset"));
      std::uint64_t bytes = 0;
      std::memcpy(&bytes, f.appended.data() + offset, sizeof bytes);
      EXPECT_EQ(offset, end) << e.attributes.at("Name") << ": blocks follow each other";
      end = offset + sizeof bytes + bytes;
    }
  EXPECT_EQ(end, f.appended.size());
}

TEST(VtkWriter, EmptyPolyDataIsValid) {
  const fs::path file = temp_dir() / "empty.vtp";
  pbdwood::write_vtp(file, pbdwood::VtpPolyData{});
  const VtpFile f(file);
  EXPECT_EQ(f.find("Piece", "PolyData").attributes.at("NumberOfPoints"), "0");
  EXPECT_TRUE(f.values<double>(f.find("DataArray", "Points")).empty());
}

TEST(VtkWriter, RejectsInconsistentData) {
  const fs::path file = temp_dir() / "bad.vtp";
  {
    pbdwood::VtpPolyData d = tiny();
    d.point_data[0].values.resize(3, 3);
    EXPECT_THROW(pbdwood::write_vtp(file, d), std::invalid_argument);
  }
  {
    pbdwood::VtpPolyData d = tiny();
    d.lines.add(std::vector<std::int64_t>{2, 4});  // point 4 of 4
    EXPECT_THROW(pbdwood::write_vtp(file, d), std::invalid_argument);
  }
  {
    pbdwood::VtpPolyData d = tiny();
    d.verts.offsets.back() = 3;  // ends before the connectivity does
    EXPECT_THROW(pbdwood::write_vtp(file, d), std::invalid_argument);
  }
  EXPECT_FALSE(fs::exists(file));
  try {
    pbdwood::write_vtp(temp_dir() / "no-such-dir" / "x.vtp", tiny());
    ADD_FAILURE() << "wrote into a missing directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-dir/x.vtp"), std::string::npos) << e.what();
  }
}

TEST(VtkWriter, PvdListsTheFramesWithExactTimes) {
  pbdwood::PvdSeries pvd;
  const std::vector<double> times = {0.0, 1.0 / 60.0, 0.1 + 0.2};
  pvd.add(times[0], "frame_000000.vtp");
  pvd.add(times[1], "frame_000001.vtp");
  pvd.add(times[2], "a&b.vtp");
  const fs::path file = temp_dir() / "series.pvd";
  pvd.write(file);
  const std::vector<Element> elements = parse_xml(read_file(file));
  ASSERT_EQ(elements.size(), 5u);
  EXPECT_EQ(elements[0].name, "VTKFile");
  EXPECT_EQ(elements[0].attributes.at("type"), "Collection");
  EXPECT_EQ(elements[1].name, "Collection");
  const std::vector<std::string> files = {"frame_000000.vtp", "frame_000001.vtp", "a&b.vtp"};
  for (int k = 0; k < 3; ++k) {
    const Element& e = elements[2 + k];
    EXPECT_EQ(e.name, "DataSet");
    EXPECT_EQ(e.parent, "Collection");
    EXPECT_EQ(std::stod(e.attributes.at("timestep")), times[k]) << "round trip of the time";
    EXPECT_EQ(e.attributes.at("part"), "0");
    EXPECT_EQ(e.attributes.at("file"), files[k]);
  }
}

// A frame of a real model: the arrays ParaView users see, their sizes and a few of their values.
TEST(VtkWriter, FrameOfAModel) {
  const wood::Scene scene = pbdwood::test::beam_scene(
      "[0.04, 0.02, 0.02]",
      R"("supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [0.005, 1, 1]]}],)"
      R"( "end_time_s": 0.01)");
  pbdwood::Model model = pbdwood::build_lattice_model(scene, pbdwood::test::numerics(1, 1));
  const int n = model.particles.size();
  ASSERT_GT(n, 0);
  model.particles.x.col(1) += Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  model.particles.v.col(2) = Eigen::Vector3d(4, 5, 6);

  const fs::path file = temp_dir() / "frame.vtp";
  pbdwood::write_vtp(file, model);
  const VtpFile f(file);
  const Element& piece = f.find("Piece", "PolyData");
  EXPECT_EQ(std::stoi(piece.attributes.at("NumberOfPoints")), n);
  EXPECT_EQ(std::stoi(piece.attributes.at("NumberOfVerts")), n);
  EXPECT_EQ(std::stoul(piece.attributes.at("NumberOfLines")), model.rods.rods.size());
  const std::map<std::string, int> components = {
      {"displacement", 3},       {"velocity", 3},           {"strain_fibre_frame", 6},
      {"stress_fibre_frame", 6}, {"stress_along_fibre", 1}, {"failure_index", 4},
      {"critical_mode", 1},      {"inverse_mass", 1}};
  for (const auto& [name, k] : components) {
    const Element& e = f.find("DataArray", "PointData", name);
    EXPECT_EQ(std::stoi(e.attributes.at("NumberOfComponents")), k) << name;
    EXPECT_EQ(f.values<double>(e).size(), static_cast<std::size_t>(k * n)) << name;
  }
  const std::vector<double> u = f.values<double>(f.find("DataArray", "PointData", "displacement"));
  const Eigen::Vector3d u1 = model.particles.x.col(1) - model.particles.rest_x.col(1);
  EXPECT_EQ(u[3], u1.x());
  EXPECT_EQ(u[4], u1.y());
  EXPECT_EQ(u[5], u1.z());
  EXPECT_EQ(u[0], 0.0);
  const std::vector<double> v = f.values<double>(f.find("DataArray", "PointData", "velocity"));
  EXPECT_EQ(v[6], 4.0);
  EXPECT_EQ(v[8], 6.0);
  const std::vector<double> w = f.values<double>(f.find("DataArray", "PointData", "inverse_mass"));
  for (int i = 0; i < n; ++i) EXPECT_EQ(w[i], model.particles.inv_mass[i]) << i;
  // Only particle 1 moved, so some group is strained and its stress is the model's stiffness
  // times its strain (axis_moduli).
  const std::vector<double> e =
      f.values<double>(f.find("DataArray", "PointData", "strain_fibre_frame"));
  const std::vector<double> s =
      f.values<double>(f.find("DataArray", "PointData", "stress_fibre_frame"));
  const wood::Matrix6d C = pbdwood::axis_moduli(model.material.elastic);
  int strained = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Map<const wood::Vector6d> ei(&e[6 * i]), si(&s[6 * i]);
    if (ei.norm() == 0) continue;
    ++strained;
    EXPECT_LE((C * ei - si).norm(), 1e-12 * si.norm()) << i;
  }
  EXPECT_GT(strained, 0);
  // The failure fields are the stress's: sigma_L, and wood::failure_indices of it.
  const std::vector<double> along =
      f.values<double>(f.find("DataArray", "PointData", "stress_along_fibre"));
  const std::vector<double> index =
      f.values<double>(f.find("DataArray", "PointData", "failure_index"));
  const std::vector<double> mode =
      f.values<double>(f.find("DataArray", "PointData", "critical_mode"));
  for (int i = 0; i < n; ++i) {
    const Eigen::Map<const wood::Vector6d> si(&s[6 * i]);
    EXPECT_EQ(along[i], si[wood::vL]) << i;
    const wood::FailureIndices k = wood::failure_indices(si, model.material.strength);
    EXPECT_EQ(index[4 * i + 0], k.fibre_tension) << i;
    EXPECT_EQ(index[4 * i + 1], k.fibre_compression) << i;
    EXPECT_EQ(index[4 * i + 2], k.matrix_tension) << i;
    EXPECT_EQ(index[4 * i + 3], k.matrix_compression) << i;
    const auto largest = std::max_element(&index[4 * i], &index[4 * i] + 4);
    EXPECT_EQ(mode[i], static_cast<double>(largest - &index[4 * i])) << i;
  }
  const std::vector<std::int64_t> c =
      f.values<std::int64_t>(f.find("DataArray", "Lines", "connectivity"));
  EXPECT_EQ(c, std::vector<std::int64_t>(model.rods.chain.begin(), model.rods.chain.end()));
}

/// A spruce bar 100 x 20 x 20 mm at 5 mm spacing pulled apart along the grain in static load
/// steps, with fracture, and the Voronoi fracture mesh if `voronoi`.
wood::Scene pulled_bar(bool voronoi) {
  return wood::parse_scene(
      R"({"name": "pulled", "geometry": {"type": "box", "size": [0.1, 0.02, 0.02]},
      "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
      "material": {"preset": "sitka-spruce"},
      "supports": [{"name": "grip", "type": "clamp", "box": [[-1, -1, -1], [0.006, 1, 1]]}],
      "loads": [{"name": "pull", "type": "displacement", "box": [[0.094, -1, -1], [1, 1, 1]],
                 "value": [0.0015, 0, 0], "ramp_s": 1.0}],
      "gravity": [0, 0, 0], "end_time_s": 1.0,
      "pbd": {"spacing_m": 0.005, "mode": "static", "dt_s": 0.005, "fracture": true,
              "voronoi_mesh": )" +
          std::string(voronoi ? "true" : "false") + "}}",
      "pulled.json");
}

// A frame of a bar pulled apart along the grain: the fracture's fields on the particles of the
// groups it cut, and the criterion as the fracture evaluated it.
TEST(VtkWriter, AFrameOfABrokenBarShowsTheCrack) {
  const wood::Scene scene = pulled_bar(false);
  const pbdwood::Numerics numerics = pbdwood::resolve_numerics(scene);
  pbdwood::Model model = pbdwood::build_lattice_model(scene, numerics);
  pbdwood::Solver solver(model, numerics);
  pbdwood::Fracture fracture(model);
  while (fracture.events().empty() && solver.time() < scene.end_time_s) {
    fracture.step(solver);
  }
  ASSERT_FALSE(fracture.events().empty());
  const pbdwood::VtpPolyData d = pbdwood::frame_poly_data(model, &fracture);
  const auto array = [&](const std::string& name) -> const Eigen::MatrixXd& {
    for (const pbdwood::VtpArray& a : d.point_data)
      if (a.name == name) return a.values;
    throw std::runtime_error("no array " + name);
  };
  const Eigen::MatrixXd& damage = array("damage");
  const Eigen::MatrixXd& failed = array("failed_mode");
  ASSERT_EQ(damage.rows(), pbdwood::kSofteningModes);
  ASSERT_EQ(failed.rows(), 1);
  // A group cut through in fibre tension: damage 1 in that mode, its fibre bit set.
  for (const pbdwood::FractureEvent& e : fracture.events()) {
    const int i = model.groups.centre[e.group];
    EXPECT_EQ(e.mode, pbdwood::softening_fibre);
    EXPECT_EQ(damage(pbdwood::softening_fibre, i), 1.0) << i;
    EXPECT_EQ(static_cast<int>(failed(0, i)) & 1, 1) << i;
  }
  // Away from the crack's band the material is intact. (Beside it, the shear at the crack's
  // front may start a split: the matrix mode's index counts the LR and LT shear.)
  const Eigen::Vector3d crack = fracture.events().front().point;
  const double spacing = 0.005;
  int intact = 0;
  for (int g = 0; g < model.groups.size(); ++g) {
    const int i = model.groups.centre[g];
    if (std::abs(model.particles.rest_x(0, i) - crack.x()) < 2.5 * spacing) continue;
    EXPECT_EQ(damage.col(i), Eigen::Vector2d::Zero()) << i;
    EXPECT_EQ(failed(0, i), 0.0) << i;
    ++intact;
  }
  EXPECT_GT(intact, model.groups.size() / 2);
  // The criterion's fields are the fracture's own evaluation of the step.
  const Eigen::MatrixXd& index = array("failure_index");
  for (int g = 0; g < model.groups.size(); ++g)
    EXPECT_EQ(index.col(model.groups.centre[g]), fracture.failure().index.col(g)) << g;
}

// The open surface of the bar's Voronoi fracture mesh: at rest the box's faces alone; once the
// first groups are cut, also the faces between the cells their cut unlinked, each across a cut
// group's plane.
TEST(CrackSurface, ACutOpensTheFacesAcrossItsPlane) {
  const wood::Scene scene = pulled_bar(true);
  const pbdwood::Numerics numerics = pbdwood::resolve_numerics(scene);
  pbdwood::SamplingStatistics stats;
  pbdwood::SurfaceMesh surface;
  pbdwood::Model model = pbdwood::build_scene_model(scene, numerics, &stats, &surface);
  const pbdwood::FractureMesh mesh = pbdwood::scene_fracture_mesh(scene, numerics, model, surface);
  const pbdwood::CrackSurface crack(mesh, model);
  const auto area = [&](const std::vector<pbdwood::FaceState>& f, pbdwood::FaceState which) {
    double a = 0;
    for (int t = 0; t < mesh.triangle_count(); ++t)
      if (f[static_cast<std::size_t>(t)] == which) {
        const Eigen::Vector3d p0 = mesh.rest_vertices.col(mesh.triangles(0, t));
        const Eigen::Vector3d p1 = mesh.rest_vertices.col(mesh.triangles(1, t));
        const Eigen::Vector3d p2 = mesh.rest_vertices.col(mesh.triangles(2, t));
        a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
      }
    return a;
  };
  const std::vector<pbdwood::FaceState> rest = crack.faces(mesh, model);
  const double box = 2 * (0.1 * 0.02 + 0.1 * 0.02 + 0.02 * 0.02);
  EXPECT_NEAR(area(rest, pbdwood::face_surface), box, 1e-9 * box);
  EXPECT_EQ(area(rest, pbdwood::face_crack), 0.0);

  pbdwood::Solver solver(model, numerics);
  pbdwood::Fracture fracture(model);
  while (fracture.events().empty() && solver.time() < scene.end_time_s) fracture.step(solver);
  ASSERT_FALSE(fracture.events().empty());
  const std::vector<pbdwood::FaceState> now = crack.faces(mesh, model);
  EXPECT_NEAR(area(now, pbdwood::face_surface), box, 1e-9 * box);
  EXPECT_GT(area(now, pbdwood::face_crack), 0.0);
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    if (now[static_cast<std::size_t>(t)] != pbdwood::face_crack) continue;
    const Eigen::Vector3d xi = model.particles.rest_x.col(mesh.triangle_cell[t]);
    const Eigen::Vector3d xj = model.particles.rest_x.col(mesh.triangle_neighbour[t]);
    bool across = false;
    for (const pbdwood::FractureEvent& e : fracture.events())
      across = across || ((xi - e.point).dot(e.normal) < 0) != ((xj - e.point).dot(e.normal) < 0);
    EXPECT_TRUE(across) << t;
  }
  const fs::path file = temp_dir() / "surface.vtu";
  Eigen::Matrix3Xd skinned;
  pbdwood::skin_fracture_mesh(mesh, model, skinned);
  pbdwood::write_surface_vtu(file, mesh, skinned, now);
  EXPECT_GT(fs::file_size(file), 0u);
}

}  // namespace
