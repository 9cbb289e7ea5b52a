#include "fem_reference/run_output.hpp"

#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>
#include <deal.II/lac/full_matrix.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <system_error>

#include "fem_reference/skeleton_mesh.hpp"
#include "wood/material_json.hpp"
#include "wood/staged_directory.hpp"

namespace fem_reference {

namespace fs = std::filesystem;

namespace {
bool is_root(MPI_Comm comm) { return dealii::Utilities::MPI::this_mpi_process(comm) == 0; }

const char* kind_name(HandleHistory::Kind k) {
  switch (k) {
    case HandleHistory::Kind::clamp:
      return "clamp";
    case HandleHistory::Kind::roller:
      return "roller";
    case HandleHistory::Kind::force:
      return "force";
    case HandleHistory::Kind::displacement:
      return "displacement";
  }
  return "?";
}

dealii::FullMatrix<double> rows(const std::vector<Eigen::Vector3d>& v) {
  dealii::FullMatrix<double> m(static_cast<unsigned int>(v.size()), 3);
  for (unsigned int i = 0; i < v.size(); ++i)
    for (unsigned int j = 0; j < 3; ++j) m(i, j) = v[i][j];
  return m;
}
}  // namespace

StagedDirectory::StagedDirectory(fs::path target, MPI_Comm comm)
    : m_target(wood::normalised_directory(target)), m_comm(comm) {
  m_pid = static_cast<long>(::getpid());
  MPI_Bcast(&m_pid, 1, MPI_LONG, 0, m_comm);
  m_staging = wood::hidden_sibling(m_target, ".partial-", m_pid);
  root_then_broadcast([&] { wood::create_staging_directory(m_staging); });
}

StagedDirectory::~StagedDirectory() {
  if (m_committed) return;
  // Every rank tries: an error may unwind on one rank only.
  std::error_code ec;
  fs::remove_all(m_staging, ec);
}

void StagedDirectory::commit() {
  MPI_Barrier(m_comm);
  root_then_broadcast([&] { wood::commit_staging_directory(m_staging, m_target, m_pid); });
  m_committed = true;
}

void StagedDirectory::root_then_broadcast(const std::function<void()>& step) const {
  // Rank 0 runs the file-system step; every rank throws its message if it failed.
  std::string what;
  if (is_root(m_comm)) {
    try {
      step();
    } catch (const std::exception& e) {
      what = e.what();
    }
  }
  what = dealii::Utilities::MPI::broadcast(m_comm, what, 0);
  if (!what.empty()) throw std::runtime_error(what);
}

void write_curves_hdf5(const fs::path& file, const RunResult& result, const wood::Scene& scene,
                       MPI_Comm comm) {
  if (!is_root(comm)) return;
  using dealii::HDF5::File;
  File h5(file.string(), File::FileAccessMode::create);
  h5.set_attribute("method", std::string("fem"));
  h5.set_attribute("scene", scene.name);
  const auto n = static_cast<hsize_t>(result.steps.size());
  std::vector<double> time, dissipated, work, stored, max_damage;
  std::vector<unsigned int> newton, linear;
  std::vector<Eigen::Vector3d> mode_damage, crushing;
  for (const auto& s : result.steps) {
    mode_damage.emplace_back(s.max_mode_damage[0], s.max_mode_damage[1], s.max_mode_damage[2]);
    crushing.emplace_back(s.max_crushing_strain[0], s.max_crushing_strain[1],
                          s.max_crushing_strain[2]);
    time.push_back(s.time_s);
    dissipated.push_back(s.dissipated_energy_J);
    work.push_back(s.external_work_J);
    stored.push_back(s.elastic_energy_J);
    max_damage.push_back(s.max_damage);
    newton.push_back(s.newton_iterations);
    linear.push_back(s.linear_iterations);
  }
  h5.create_dataset<double>("time_s", {n}).write(time);
  h5.create_dataset<unsigned int>("newton_iterations", {n}).write(newton);
  h5.create_dataset<unsigned int>("linear_iterations", {n}).write(linear);
  h5.create_dataset<double>("dissipated_energy_J", {n}).write(dissipated);
  h5.create_dataset<double>("external_work_J", {n}).write(work);
  h5.create_dataset<double>("elastic_energy_J", {n}).write(stored);
  h5.create_dataset<double>("max_damage", {n}).write(max_damage);
  // Per step, the largest damage of each mode (ft, mt, ms) and the largest crushing strain
  // -eps_p along L, R, T over all points.
  h5.create_dataset<double>("max_mode_damage", {n, 3}).write(rows(mode_damage));
  h5.create_dataset<double>("max_crushing_strain", {n, 3}).write(rows(crushing));
  auto handles = h5.create_group("handles");
  for (const auto& h : result.handles) {
    auto g = handles.create_group(h.name);
    g.set_attribute("kind", std::string(kind_name(h.kind)));
    g.create_dataset<double>("displacement_m", {n, 3}).write(rows(h.displacement_m));
    g.create_dataset<double>("reaction_force_N", {n, 3}).write(rows(h.reaction_force_N));
  }
}

void write_summary_json(const fs::path& file, const RunResult& result, const wood::Scene& scene,
                        const ProblemSettings& settings, MPI_Comm comm) {
  if (!is_root(comm)) return;
  using nlohmann::json;
  const auto entry = [](const HandleHistory& h) {
    double peak = 0;
    for (const auto& r : h.reaction_force_N) peak = std::max(peak, r.norm());
    const Eigen::Vector3d u = h.displacement_m.back(), r = h.reaction_force_N.back();
    return json{{"name", h.name},
                {"kind", kind_name(h.kind)},
                {"displacement_m", {u[0], u[1], u[2]}},
                {"reaction_force_N", {r[0], r[1], r[2]}},
                {"peak_force_N", peak}};
  };
  json loads = json::array(), supports = json::array();
  for (const auto& h : result.handles)
    (h.kind == HandleHistory::Kind::clamp || h.kind == HandleHistory::Kind::roller ? supports
                                                                                   : loads)
        .push_back(entry(h));
  const json j{{"method", "fem"},
               {"scene", scene.name},
               {"scene_file", scene.file.string()},
               {"material", wood::material_json(scene.material)},
               {"wall_time_s", result.wall_time_s},
               {"dofs", result.dofs},
               {"cells", result.cells},
               {"ranks", result.ranks},
               {"load_steps", result.load_steps},
               {"newton_iterations", result.newton_iterations},
               {"linear_iterations", result.linear_iterations},
               {"loads", loads},
               {"supports", supports},
               {"fractured", result.fractured},
               {"damage_model", result.damage},
               {"dissipated_energy_J", result.steps.back().dissipated_energy_J},
               // Largest over the run (damage and crushing never decrease): zero while every
               // failure index stays below 1, where they start.
               {"max_damage", result.steps.back().max_damage},
               {"max_crushing_strain", result.steps.back().max_crushing_strain},
               {"stopped_early", result.stopped},
               {"ended_by_test", result.ended_by_test},
               {"stop_message", result.stop_message},
               {"load_step_cutbacks", result.cutbacks},
               {"secant_retries", result.secant_retries},
               {"fem",
                {{"degree", settings.degree},
                 {"cells_per_axis", settings.cells},
                 {"skeleton_edge_m", settings.skeleton_edge_m},
                 {"linear_solver", settings.linear.method},
                 {"preconditioner",
                  settings.linear.method == "matrix_free"
                      ? "p-multigrid (Chebyshev; Q1 + " + settings.linear.preconditioner + ")"
                      : settings.linear.preconditioner},
                 {"cg_relative_tolerance", settings.linear.relative_tolerance},
                 {"newton_tolerance", settings.newton_tolerance},
                 {"viscosity_s", settings.viscosity_s},
                 {"tangent", settings.consistent_tangent ? "consistent" : "secant"},
                 {"damage_integration", settings.implex ? "impl-ex" : "implicit"}}},
               {"timings_s",
                {{"assembly", result.assembly_s},
                 {"operator_setup", result.operator_setup_s},
                 {"amg_setup", result.amg_setup_s},
                 {"cg_solve", result.cg_solve_s}}}};
  std::ofstream out(file);
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

RunResult run_to_directory(const wood::Scene& scene, ProblemSettings settings,
                           const fs::path& out_dir, MPI_Comm comm) {
  StagedDirectory dir(out_dir, comm);
  settings.output_dir = dir.staging();
  // A skeleton is meshed into the output directory first, and solved on that mesh.
  const wood::Scene solved = scene.geometry.type == wood::Geometry::Type::skeleton
                                 ? scene_with_skeleton_mesh(scene, settings.skeleton_edge_m,
                                                            dir.staging() / "mesh.msh", comm)
                                 : scene;
  OrthotropicProblem<3> problem(solved, settings, comm);
  const RunResult result = problem.run();
  write_curves_hdf5(dir.staging() / "curves.h5", result, solved, comm);
  write_summary_json(dir.staging() / "summary.json", result, solved, settings, comm);
  dir.commit();
  return result;
}

}  // namespace fem_reference
