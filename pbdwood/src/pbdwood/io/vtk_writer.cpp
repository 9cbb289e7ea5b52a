#include "pbdwood/io/vtk_writer.hpp"

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "pbdwood/io/vtk_appended.hpp"
#include "pbdwood/solver/group_failure.hpp"

namespace pbdwood {

namespace {

using namespace vtk_xml;

void check_cells(const VtpCells& c, Eigen::Index points, const char* what) {
  std::int64_t previous = 0;
  for (const std::int64_t o : c.offsets) {
    if (o < previous)
      throw std::invalid_argument(std::string("write_vtp: ") + what + " offsets decrease");
    previous = o;
  }
  if (previous != static_cast<std::int64_t>(c.connectivity.size()))
    throw std::invalid_argument(std::string("write_vtp: ") + what + " offsets end at " +
                                std::to_string(previous) + ", the connectivity has " +
                                std::to_string(c.connectivity.size()) + " entries");
  for (const std::int64_t id : c.connectivity)
    if (id < 0 || id >= points)
      throw std::invalid_argument(std::string("write_vtp: ") + what + " point id " +
                                  std::to_string(id) + " outside [0, " + std::to_string(points) +
                                  ")");
}

}  // namespace

void write_vtp(const std::filesystem::path& file, const VtpPolyData& data) {
  const Eigen::Index n = data.points.cols();
  check_cells(data.verts, n, "verts");
  check_cells(data.lines, n, "lines");
  for (const VtpArray& a : data.point_data) {
    if (a.name.empty()) throw std::invalid_argument("write_vtp: a point data array has no name");
    if (a.values.cols() != n || a.values.rows() < 1)
      throw std::invalid_argument(
          "write_vtp: point data '" + a.name + "' is " + std::to_string(a.values.rows()) + " x " +
          std::to_string(a.values.cols()) + ", expected k x " + std::to_string(n));
  }

  std::ostringstream xml;
  AppendedLayout layout;
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\""
      << kByteOrder << "\" header_type=\"UInt64\">\n  <PolyData>\n    <Piece NumberOfPoints=\"" << n
      << "\" NumberOfVerts=\"" << data.verts.size() << "\" NumberOfLines=\"" << data.lines.size()
      << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n      <PointData>\n";
  for (const VtpArray& a : data.point_data)
    layout.array(xml, "        ", "Float64", a.name, a.values.rows(), a.values.data(),
                 static_cast<std::uint64_t>(a.values.size()) * sizeof(double));
  xml << "      </PointData>\n      <Points>\n";
  layout.array(xml, "        ", "Float64", "Points", 3, data.points.data(),
               static_cast<std::uint64_t>(data.points.size()) * sizeof(double));
  xml << "      </Points>\n";
  layout.cells(xml, "Verts", data.verts);
  layout.cells(xml, "Lines", data.lines);
  xml << "    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";

  layout.write_file(file, xml.str());
}

std::vector<VtpArray> group_state_arrays(const Model& model, const Fracture* fracture) {
  const int n = model.particles.size();
  // Strain, stress and failure state of each particle's own group: Voigt [L,R,T,RT,LT,LR]
  // (engineering shear), the stress along the fibres signed (tension > 0), the index of each
  // failure mode (group_failure.hpp) and the mode closest to failing. A fracture has evaluated
  // them at its last update, before that step's cuts; before its first, they are evaluated here.
  GroupFailure evaluated;
  const bool updated = fracture && fracture->failure().index.cols() == model.groups.size();
  if (!updated) evaluate_group_failure(model, evaluated);
  const GroupFailure& failure = updated ? fracture->failure() : evaluated;
  Eigen::MatrixXd strain = Eigen::MatrixXd::Zero(6, n), stress = Eigen::MatrixXd::Zero(6, n);
  Eigen::MatrixXd index = Eigen::MatrixXd::Zero(kFailureModes, n);
  Eigen::MatrixXd along_fibre = Eigen::MatrixXd::Zero(1, n), mode = Eigen::MatrixXd::Zero(1, n);
  for (int g = 0; g < model.groups.size(); ++g) {
    const int i = model.groups.centre[g];
    strain.col(i) = failure.strain.col(g);
    stress.col(i) = failure.stress.col(g);
    index.col(i) = failure.index.col(g);
    along_fibre(0, i) = failure.stress(wood::vL, g);
    mode(0, i) = failure.critical_mode[static_cast<std::size_t>(g)];
  }
  std::vector<VtpArray> out;
  out.push_back({"strain_fibre_frame", std::move(strain)});
  out.push_back({"stress_fibre_frame", std::move(stress)});
  out.push_back({"stress_along_fibre", std::move(along_fibre)});
  out.push_back({"failure_index", std::move(index)});
  out.push_back({"critical_mode", std::move(mode)});
  if (!fracture) return out;
  const Eigen::Matrix<double, kSofteningModes, Eigen::Dynamic> group_damage =
      fracture->group_damage();
  Eigen::MatrixXd damage = Eigen::MatrixXd::Zero(kSofteningModes, n);
  Eigen::MatrixXd failed = Eigen::MatrixXd::Zero(1, n);
  for (int g = 0; g < model.groups.size(); ++g) {
    const int i = model.groups.centre[g];
    damage.col(i) = group_damage.col(g);
    for (int m = 0; m < kSofteningModes; ++m)
      if (fracture->failed(m, g)) failed(0, i) += 1 << m;
  }
  out.push_back({"damage", std::move(damage)});
  out.push_back({"failed_mode", std::move(failed)});
  return out;
}

VtpPolyData frame_poly_data(const Model& model, const Fracture* fracture) {
  const Particles& p = model.particles;
  const int n = p.size();
  VtpPolyData d;
  d.points = p.x;
  for (std::int64_t i = 0; i < n; ++i) d.verts.add({&i, 1});
  std::vector<std::int64_t> ids;
  for (const Rod& rod : model.rods.rods) {
    ids.clear();
    for (int k = 0; k < rod.count; ++k) ids.push_back(model.rods.chain[rod.first + k]);
    d.lines.add(ids);
  }

  d.point_data.push_back({"displacement", p.x - p.rest_x});
  d.point_data.push_back({"velocity", p.v});
  for (VtpArray& a : group_state_arrays(model, fracture)) d.point_data.push_back(std::move(a));
  d.point_data.push_back({"inverse_mass", p.inv_mass.transpose()});
  return d;
}

void write_vtp(const std::filesystem::path& file, const Model& model, const Fracture* fracture) {
  write_vtp(file, frame_poly_data(model, fracture));
}

void PvdSeries::write(const std::filesystem::path& file) const {
  std::ofstream out(file);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  // max_digits10: the times read back are the doubles the run used.
  out.precision(std::numeric_limits<double>::max_digits10);
  for (const Entry& e : m_entries)
    out << "    <DataSet timestep=\"" << e.time << "\" part=\"0\" file=\"" << xml_escaped(e.file)
        << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
}

}  // namespace pbdwood
