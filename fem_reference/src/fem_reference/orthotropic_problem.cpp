#include "fem_reference/orthotropic_problem.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fem_reference/cell_assembly.hpp"
#include "fem_reference/load_step_control.hpp"
#include "fem_reference/region_geometry.hpp"
#include "fem_reference/voigt.hpp"

namespace fem_reference {

using namespace dealii;

namespace {

// QGaussSimplex has rules for 1 to 4 points per direction; FE_SimplexP on tetrahedra takes
// degrees 1 and 2 (the degrees whose support points deal.II 9.4 defines in 3D).
constexpr unsigned int k_max_simplex_degree = 2;
constexpr unsigned int k_max_simplex_points = 4;

// The scene's cell kind, and the settings that a tetrahedral mesh does not take.
CellKind checked_cell_kind(const wood::Scene& scene, const ProblemSettings& settings) {
  const CellKind kind = scene_cell_kind(scene);
  if (kind == CellKind::hexahedra) return kind;
  const std::string where = scene.file.string() + ": ";
  const std::string mesh = scene.geometry.type == wood::Geometry::Type::skeleton
                               ? std::string("the skeleton's generated mesh")
                               : "geometry.file " + scene.geometry.mesh_file.string();
  if (settings.linear.method == "matrix_free")
    throw wood::SceneError(where +
                           "fem.linear_solver: \"matrix_free\" takes hexahedral meshes "
                           "only, and " +
                           mesh + " is tetrahedral; use \"amg\"");
  if (settings.degree < 1 || settings.degree > k_max_simplex_degree)
    throw wood::SceneError(where + "fem.degree: tetrahedral meshes (" + mesh +
                           ") take degrees 1 to " + std::to_string(k_max_simplex_degree));
  return kind;
}

std::unique_ptr<parallel::DistributedTriangulationBase<3>> make_triangulation(CellKind kind,
                                                                              MPI_Comm comm) {
  if (kind == CellKind::tetrahedra)
    return std::make_unique<parallel::fullydistributed::Triangulation<3>>(comm);
  return std::make_unique<parallel::distributed::Triangulation<3>>(comm);
}

std::unique_ptr<FiniteElement<3>> scalar_element(CellKind kind, unsigned int degree) {
  if (kind == CellKind::tetrahedra) return std::make_unique<FE_SimplexP<3>>(degree);
  return std::make_unique<FE_Q<3>>(degree);
}

std::unique_ptr<Mapping<3>> make_mapping(CellKind kind) {
  if (kind == CellKind::tetrahedra) return std::make_unique<MappingFE<3>>(FE_SimplexP<3>(1));
  return std::make_unique<MappingQ1<3>>();
}

// The Gauss rule of n points per direction on the cells (d = 3) or faces (d = 2).
template <int d>
Quadrature<d> quadrature(CellKind kind, unsigned int n) {
  if (kind == CellKind::tetrahedra) return QGaussSimplex<d>(std::min(n, k_max_simplex_points));
  return QGauss<d>(n);
}

}  // namespace

template <int dim>
OrthotropicProblem<dim>::OrthotropicProblem(const wood::Scene& scene, ProblemSettings settings,
                                            MPI_Comm comm, VerificationHooks hooks)
    : m_comm(comm),
      m_scene(scene),
      m_settings(std::move(settings)),
      m_hooks(std::move(hooks)),
      m_pcout(std::cout, m_settings.progress && Utilities::MPI::this_mpi_process(comm) == 0),
      m_wall(comm, true),
      m_cell_kind(checked_cell_kind(m_scene, m_settings)),
      m_triangulation(make_triangulation(m_cell_kind, comm)),
      m_fe(*scalar_element(m_cell_kind, m_settings.degree), dim),
      m_dof_handler(*m_triangulation),
      m_mapping(make_mapping(m_cell_kind)),
      // Gauss with degree+1 points per direction integrates the stiffness of an affine cell
      // exactly, and is the standard choice for FE_Q(degree) (step-8); QGaussSimplex(degree + 1)
      // is exact to polynomial degree 2 degree + 1 on a tetrahedron, more than the degree
      // 2 (degree - 1) of the stiffness integrand of an affine P(degree) cell.
      m_quadrature(quadrature<dim>(m_cell_kind, m_settings.degree + 1)),
      m_face_quadrature(quadrature<dim - 1>(m_cell_kind, m_settings.degree + 1)),
      m_disc{comm, *m_mapping, m_dof_handler, m_quadrature, m_face_quadrature},
      m_handles(m_scene, m_hooks, m_disc),
      m_output(m_settings.output_dir, m_settings.degree, m_disc) {}

template <int dim>
RunResult OrthotropicProblem<dim>::run() {
  m_wall.restart();
  m_result = RunResult{};
  make_grid();
  setup_system();
  setup_quadrature_point_history();
  m_result.setup_s = m_wall.wall_time();
  m_result.dofs = m_dof_handler.n_dofs();
  m_result.cells = m_triangulation->n_global_active_cells();
  m_result.ranks = Utilities::MPI::n_mpi_processes(m_comm);
  m_result.load_steps = m_settings.load_steps;

  // Pseudo time: the load steps divide the longest load ramp of the scene (quasi-statics has no
  // use for the hold phase after it). Without ramps every load is applied in full at step 1.
  double t_end = 0;
  for (const auto& l : m_scene.loads) t_end = std::max(t_end, l.ramp_s);
  if (t_end == 0) t_end = 1;

  m_solution = 0;
  m_ghosted = m_solution;
  m_newton->reinit(m_locally_owned, m_comm);
  m_work.restart();
  m_dt = 0;
  StepRecord initial;
  record_state(0.0, 0.0, initial);
  m_result.steps.push_back(initial);
  m_output.write(0, 0.0, m_ghosted, m_qp_data);

  solve_load_path(t_end);
  m_result.fractured = m_result.steps.back().max_damage >= 0.99;
  const BackendSetupTimes setup = m_backend->setup_times();
  m_result.operator_setup_s = setup.operator_s;
  m_result.amg_setup_s = setup.preconditioner_s;
  m_result.wall_time_s = m_wall.wall_time();
  return m_result;
}

template <int dim>
void OrthotropicProblem<dim>::make_grid() {
  if (m_cell_kind == CellKind::tetrahedra)
    m_mesh = make_tetrahedral_mesh(
        static_cast<parallel::fullydistributed::Triangulation<dim>&>(*m_triangulation), m_scene);
  else
    m_mesh = make_mesh(*m_triangulation, m_scene, m_settings.cells, m_hooks.interior_distortion);
  m_box = BoxMembership(m_mesh.extent);
}

template <int dim>
Point<dim> OrthotropicProblem<dim>::centre() const {
  const Eigen::Vector3d c = 0.5 * (m_mesh.lo + m_mesh.hi);
  return Point<dim>(c[0], c[1], c[2]);
}

template <int dim>
void OrthotropicProblem<dim>::setup_system() {
  m_dof_handler.distribute_dofs(m_fe);
  m_locally_owned = m_dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(m_dof_handler, m_locally_relevant);

  m_solution.reinit(m_locally_owned, m_comm);
  m_ghosted.reinit(m_locally_owned, m_locally_relevant, m_comm);
  m_system_rhs.reinit(m_locally_owned, m_comm);

  m_result.handles = m_handles.select(m_mesh);
  // The set of constrained DoFs is the same in every step, only the values change: the linear
  // back-end sizes its operator for the whole run from the homogeneous constraints.
  make_constraints(0.0, 0.0, false);
  m_backend =
      make_linear_backend(m_settings.linear, {m_comm, *m_mapping, m_dof_handler, m_locally_owned,
                                              m_locally_relevant, centre(), m_scene, m_pcout});
  m_backend->reinit(m_constraints);
  m_newton = std::make_unique<NewtonIteration>(
      NewtonSettings{m_settings.newton_tolerance, m_settings.max_newton_iterations,
                     m_settings.max_newton_iterations_consistent},
      *m_backend, m_pcout);
}

template <int dim>
void OrthotropicProblem<dim>::make_constraints(const double time, const double load_factor,
                                               const bool increment) {
  m_handles.make_constraints(m_constraints, m_locally_relevant, time, load_factor, increment,
                             m_ghosted);
}

namespace {

// The rank-4 basis transformation is the costly part of the history's set-up (~1e6 points at
// 1 M DoFs). Fibre fields repeat their frame over whole regions (uniform in every scene so far),
// so the stiffness of the last frame seen is reused whenever the frame is exactly the same.
class FrameStiffness {
 public:
  explicit FrameStiffness(const wood::Scene& scene)
      : m_C_material(stiffness_from_voigt(scene.material.elastic.stiffness())) {}
  const SymmetricTensor<4, 3>& at(const Tensor<2, 3>& Q) {
    if (!m_have_last || Q != m_last_Q) {
      m_last_C = rotate_to_world(m_C_material, Q);
      m_last_Q = Q;
      m_have_last = true;
    }
    return m_last_C;
  }

 private:
  SymmetricTensor<4, 3> m_C_material, m_last_C;
  Tensor<2, 3> m_last_Q;
  bool m_have_last = false;
};

// Crack band widths (constitutive.hpp, PointHistory::width): the spread of the cell's vertices
// along each material axis.
template <class Cell>
void set_crack_band_widths(const Cell& cell, const Eigen::Matrix3d& frame, PointHistory& h) {
  for (int a = 0; a < 3; ++a) {
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const unsigned int v : cell->vertex_indices()) {
      const double s_v = frame.col(a).dot(to_eigen(cell->vertex(v)));
      lo = std::min(lo, s_v);
      hi = std::max(hi, s_v);
    }
    h.width[static_cast<std::size_t>(a)] = hi - lo;
  }
}

// The unloaded history of the points of one cell (fe_values reinitialised on it).
template <class Cell>
void initialize_cell_history(const Cell& cell, const FEValues<3>& fe_values, bool damageable,
                             const wood::Scene& scene, FrameStiffness& stiffness,
                             std::vector<std::shared_ptr<QuadraturePointData>>& data,
                             MaterialPointSurvey& survey) {
  for (unsigned int q = 0; q < data.size(); ++q) {
    PointHistory& h = data[q]->committed;
    Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
    try {
      frame = scene.fibers.frame_at(to_eigen(fe_values.quadrature_point(q)));
    } catch (const std::domain_error&) {
      survey.on_fibre_axis = true;  // reported collectively, so that no rank waits alone
    }
    h.Q = frame_to_tensor(frame);
    h.C_world = stiffness.at(h.Q);
    h.stress = 0;
    set_crack_band_widths(cell, frame, h);
    h.damageable = damageable;
    if (damageable) {
      survey.h_fibre_max = std::max(survey.h_fibre_max, h.width[0]);
      survey.h_matrix_max = std::max({survey.h_matrix_max, h.width[1], h.width[2]});
    }
    data[q]->trial = h;
  }
}

}  // namespace

template <int dim>
void OrthotropicProblem<dim>::setup_quadrature_point_history() {
  m_model = damage_model(m_scene, m_settings, *m_backend);
  m_result.damage = m_model.damage;
  FEValues<dim> fe_values(*m_mapping, m_fe, m_quadrature, update_quadrature_points);
  FrameStiffness stiffness(m_scene);
  MaterialPointSurvey survey;
  survey.cells_in_elastic_region.assign(m_settings.elastic_regions.size(), 0);
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    m_qp_data.initialize(cell, m_quadrature.size());
    fe_values.reinit(cell);
    const Eigen::Vector3d centre = to_eigen(cell->center());
    bool damageable = true;
    for (std::size_t k = 0; k < m_settings.elastic_regions.size(); ++k)
      if (m_box.inside(m_settings.elastic_regions[k], centre)) {
        damageable = false;
        ++survey.cells_in_elastic_region[k];
      }
    auto data = m_qp_data.get_data(cell);
    initialize_cell_history(cell, fe_values, damageable, m_scene, stiffness, data, survey);
  }
  check_material_points(m_scene, m_model, survey, m_comm);
}

template <int dim>
void OrthotropicProblem<dim>::solve_load_path(const double t_end) {
  LoadStepControl control(m_settings.load_steps, m_settings.min_step_fraction,
                          m_settings.easy_newton_iterations, m_settings.hard_newton_iterations,
                          m_model.damage && m_model.implex ? m_settings.implex_damage_step : 0.0);
  unsigned int step = 0;
  while (!control.finished()) {
    const double load_factor = control.next();
    const double time = load_factor * t_end;
    m_dt = control.increment() * t_end;
    StepRecord record;
    record.time_s = time;
    record.load_factor = load_factor;
    const PETScWrappers::MPI::Vector start = m_solution;
    bool converged = solve_load_step(time, load_factor, record);
    const double increment = converged ? damage_increment() : 0.0;
    if (converged && control.too_coarse(increment)) {
      // IMPL-EX: the damage moved too far in one step for its one-step lag (ProblemSettings::
      // implex_damage_step); the step is redone from its start, halved.
      m_pcout << "  step at load factor " << load_factor << ": damage increment " << increment
              << ", step halved\n";
      m_solution = start;
      m_ghosted = m_solution;
      converged = false;
    }
    if (converged) {
      accept_load_step(++step, time, load_factor, record);
      control.accept(record.newton_iterations, increment);
      if (test_has_ended(load_factor)) break;
      continue;
    }
    m_result.newton_iterations += record.newton_iterations;
    m_result.linear_iterations += record.linear_iterations;
    ++m_result.cutbacks;
    if (!control.cut_back()) {
      m_result.stopped = true;
      m_result.stop_message = "load step below " + std::to_string(m_settings.min_step_fraction) +
                              " of the nominal at load factor " +
                              std::to_string(control.reached()) +
                              ": cannot go on; last converged state written";
      m_pcout << "fem_reference: " << m_result.stop_message << '\n';
      break;
    }
  }
  m_result.load_steps = step;
}

template <int dim>
bool OrthotropicProblem<dim>::test_has_ended(const double load_factor) {
  if (!m_settings.end_of_test) return false;
  const wood::EndOfTest& end = *m_settings.end_of_test;
  const std::vector<Eigen::Vector3d>& reaction = m_result.handle(end.load).reaction_force_N;
  double peak = 0;
  for (const Eigen::Vector3d& r : reaction) peak = std::max(peak, r.norm());
  const double now = reaction.back().norm();
  if (!(peak > 0 && now <= end.force_below_peak * peak)) return false;
  m_result.ended_by_test = true;
  m_result.stop_message = "end of test: the reaction of \"" + end.load + "\" fell to " +
                          std::to_string(now / peak) + " of its peak at load factor " +
                          std::to_string(load_factor);
  m_pcout << "fem_reference: " << m_result.stop_message << '\n';
  return true;
}

template <int dim>
bool OrthotropicProblem<dim>::solve_load_step(const double time, const double load_factor,
                                              StepRecord& record) {
  bool converged = m_newton->solve_step(*this, time, load_factor, record, m_result);
  if (!converged && m_model.consistent_tangent) {
    // Retry the same step once with the secant tangent (ProblemSettings::consistent_tangent).
    m_pcout << "  retrying with the secant tangent\n";
    m_model.consistent_tangent = false;
    converged = m_newton->solve_step(*this, time, load_factor, record, m_result);
    m_model.consistent_tangent = true;
    ++m_result.secant_retries;
  }
  return converged;
}

template <int dim>
void OrthotropicProblem<dim>::accept_load_step(const unsigned int step, const double time,
                                               const double load_factor, StepRecord& record) {
  m_result.newton_iterations += record.newton_iterations;
  m_result.linear_iterations += record.linear_iterations;
  // The converged stress is evaluate(committed history of the step's start, converged strain,
  // dt): recorded before that history is replaced. After the commit, an evaluation at the same
  // strain would advance the history once more (the viscous damage of item 5, IMPL-EX's
  // extrapolation of item 7).
  record_state(time, load_factor, record);
  commit_history();
  m_result.steps.push_back(record);
  m_output.write(step, time, m_ghosted, m_qp_data);
  m_pcout << "  step " << step << ": load factor " << load_factor << ", "
          << record.newton_iterations << " Newton its, max damage ft/mt/ms "
          << record.max_mode_damage[0] << '/' << record.max_mode_damage[1] << '/'
          << record.max_mode_damage[2] << ", max crushing strain L/R/T "
          << record.max_crushing_strain[0] << '/' << record.max_crushing_strain[1] << '/'
          << record.max_crushing_strain[2] << ", dissipated " << record.dissipated_energy_J
          << " J, " << m_wall.wall_time() << " s" << std::endl;
}

template <int dim>
void OrthotropicProblem<dim>::commit_history() {
  // The step converged: its trial history (from the last evaluation, at the converged state)
  // becomes the committed one.
  for (const auto& cell : m_triangulation->active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& d : m_qp_data.get_data(cell)) d->committed = d->trial;
}

template <int dim>
double OrthotropicProblem<dim>::damage_increment() const {
  double largest = 0;
  for (const auto& cell : m_triangulation->active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto& d : m_qp_data.get_data(cell))
        for (int m = 0; m < n_modes; ++m)
          largest = std::max(largest, d->trial.d[m] - d->committed.d[m]);
  return Utilities::MPI::max(largest, m_comm);
}

namespace {

// Tractions on the cell's loaded boundary faces: the surface force loads' uniform F / A, and the
// verification hook's t(x) times the load factor.
template <class Cell>
void add_face_loads(const Cell& cell, const ExternalLoads& loads, FEFaceValues<3>& fe_face_values,
                    FEFaceValues<3>& fe_face_points, Vector<double>& cell_rhs) {
  const FEValuesExtractors::Vector u(0);
  const unsigned int n_dofs = cell_rhs.size(), n_q = fe_face_values.n_quadrature_points;
  for (const unsigned int face : cell->face_indices()) {
    const auto it = loads.faces.find({cell->active_cell_index(), face});
    if (it == loads.faces.end()) continue;
    fe_face_values.reinit(cell, face);
    for (const Tensor<1, 3>& traction : it->second)
      for (unsigned int q = 0; q < n_q; ++q)
        for (unsigned int i = 0; i < n_dofs; ++i)
          cell_rhs(i) += fe_face_values[u].value(i, q) * traction * fe_face_values.JxW(q);
  }
  if (loads.load_factor == 0) return;
  const auto it = loads.traction_faces->find(cell->active_cell_index());
  if (it == loads.traction_faces->end()) return;
  for (const auto& [face, k] : it->second) {
    fe_face_points.reinit(cell, face);
    for (unsigned int q = 0; q < n_q; ++q) {
      const Eigen::Vector3d t =
          loads.load_factor *
          (*loads.tractions)[k].traction(to_eigen(fe_face_points.quadrature_point(q)));
      const Tensor<1, 3> traction_q({t[0], t[1], t[2]});
      for (unsigned int i = 0; i < n_dofs; ++i)
        cell_rhs(i) += fe_face_points[u].value(i, q) * traction_q * fe_face_points.JxW(q);
    }
  }
}

}  // namespace

template <int dim>
void OrthotropicProblem<dim>::assemble_system(const double time, const double load_factor,
                                              const bool with_matrix,
                                              const AffineConstraints<double>& constraints,
                                              const bool internal_only) {
  PETScWrappers::MPI::SparseMatrix* matrix = with_matrix ? m_backend->tangent_matrix() : nullptr;
  Assert(!with_matrix || matrix != nullptr, ExcInternalError());
  if (with_matrix) *matrix = 0;
  m_system_rhs = 0;
  bool any_damage = false;
  double energy = 0;
  FEValues<dim> fe_values(
      *m_mapping, m_fe, m_quadrature,
      update_values | update_gradients | update_quadrature_points | update_JxW_values);
  FEFaceValues<dim> fe_face_values(*m_mapping, m_fe, m_face_quadrature,
                                   update_values | update_JxW_values);
  FEFaceValues<dim> fe_face_points(*m_mapping, m_fe, m_face_quadrature,
                                   update_values | update_quadrature_points | update_JxW_values);
  const unsigned int n_dofs = m_fe.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n_dofs, n_dofs);
  Vector<double> cell_rhs(n_dofs);
  std::vector<types::global_dof_index> dofs(n_dofs);
  std::vector<SymmetricTensor<2, dim>> strains(m_quadrature.size());
  PointKernel kernel(m_fe);
  // Dead body force rho g, present in full from the first step (it is not ramped).
  Tensor<1, dim> gravity;
  if (!internal_only)
    for (int d = 0; d < dim; ++d) gravity[d] = m_scene.material.density * m_scene.gravity[d];
  const ExternalLoads loads =
      internal_only ? ExternalLoads{} : m_handles.loads_at(time, load_factor);

  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_matrix = 0;
    cell_rhs = 0;
    fe_values[FEValuesExtractors::Vector(0)].get_function_symmetric_gradients(m_ghosted, strains);
    auto data = m_qp_data.get_data(cell);
    for (unsigned int q = 0; q < strains.size(); ++q) {
      const ConstitutiveResponse r =
          evaluate(m_model, strains[q], data[q]->committed, data[q]->trial, m_dt, with_matrix);
      // The tangent differs from the elastic one wherever a point is damaged or has crushed
      // (C_ep): the preconditioner or factorisation must then be rebuilt.
      if (with_matrix && (data[q]->trial.degraded || data[q]->trial.crushed())) any_damage = true;
      if (internal_only) energy += r.stored_energy * fe_values.JxW(q);
      Tensor<1, dim> b = gravity;
      if (!loads.body.empty())
        loads.add_body_loads(b, cell->material_id(), to_eigen(fe_values.quadrature_point(q)));
      kernel.add(fe_values, q, r, b, with_matrix, m_model.consistent_tangent, cell_matrix,
                 cell_rhs);
    }
    if (with_matrix && !m_model.consistent_tangent) PointKernel::mirror(cell_matrix);
    if (!internal_only) add_face_loads(cell, loads, fe_face_values, fe_face_points, cell_rhs);
    cell->get_dof_indices(dofs);
    if (with_matrix)
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, *matrix, m_system_rhs);
    else
      constraints.distribute_local_to_global(cell_rhs, dofs, m_system_rhs);
  }
  if (with_matrix) matrix->compress(VectorOperation::add);
  m_system_rhs.compress(VectorOperation::add);
  if (with_matrix) m_any_damage = Utilities::MPI::logical_or(any_damage, m_comm);
  if (internal_only) m_energy = Utilities::MPI::sum(energy, m_comm);
}

template <int dim>
void OrthotropicProblem<dim>::record_state(const double time, const double load_factor,
                                           StepRecord& record) {
  record_energies(time, load_factor, record);
  // Internal minus external force, assembled without constraints: zero at free DoFs (to the
  // Newton tolerance), the support reaction at constrained ones.
  AffineConstraints<double> none;
  none.reinit(m_locally_relevant);
  none.close();
  assemble_system(time, load_factor, false, none);  // rhs = f_ext - f_int
  m_handles.record(time, m_solution, m_ghosted, m_system_rhs, m_result.handles);
}

template <int dim>
void OrthotropicProblem<dim>::record_energies(const double time, const double load_factor,
                                              StepRecord& record) {
  AffineConstraints<double> none;
  none.reinit(m_locally_relevant);
  none.close();
  assemble_system(time, load_factor, false, none, true);  // rhs = -f_int, m_energy = Psi
  PETScWrappers::MPI::Vector f_int = m_system_rhs;
  f_int *= -1.0;
  const double work = m_work.add(f_int, m_solution);
  record.external_work_J = work;
  record.elastic_energy_J = m_energy;
  record.dissipated_energy_J = work - m_energy;
  std::array<double, 3> dmax{{0, 0, 0}}, crush{{0, 0, 0}};
  for (const auto& cell : m_triangulation->active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto& d : m_qp_data.get_data(cell))
        for (std::size_t m = 0; m < 3; ++m) {
          dmax[m] = std::max(dmax[m], d->trial.d[m]);
          crush[m] = std::max(crush[m], -d->trial.plastic_strain[m]);
        }
  for (std::size_t m = 0; m < 3; ++m) {
    record.max_mode_damage[m] = Utilities::MPI::max(dmax[m], m_comm);
    record.max_crushing_strain[m] = Utilities::MPI::max(crush[m], m_comm);
  }
  record.max_damage =
      *std::max_element(record.max_mode_damage.begin(), record.max_mode_damage.end());
  if (m_hooks.record_field_statistics) record.stats = field_statistics_of(true);
}

template <int dim>
FieldStatistics OrthotropicProblem<dim>::field_statistics_of(const bool from_trial) const {
  FEValues<dim> fe_values(*m_mapping, m_fe, m_quadrature, update_gradients | update_JxW_values);
  std::vector<SymmetricTensor<2, dim>> strains(m_quadrature.size());
  const FEValuesExtractors::Vector u(0);
  FieldStatistics s;
  const auto sweep = [&](auto&& visit) {
    for (const auto& cell : m_dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      fe_values.reinit(cell);
      fe_values[u].get_function_symmetric_gradients(m_ghosted, strains);
      const auto data = m_qp_data.get_data(cell);
      for (unsigned int q = 0; q < strains.size(); ++q)
        visit(strains[q], from_trial ? data[q]->trial.stress : data[q]->committed.stress,
              fe_values.JxW(q));
    }
  };
  sweep([&](const auto& eps, const auto& sig, double JxW) {
    s.mean_strain += JxW * eps;
    s.mean_stress += JxW * sig;
    s.volume += JxW;
  });
  s.volume = Utilities::MPI::sum(s.volume, m_comm);
  s.mean_strain = Utilities::MPI::sum(s.mean_strain, m_comm) / s.volume;
  s.mean_stress = Utilities::MPI::sum(s.mean_stress, m_comm) / s.volume;
  sweep([&](const auto& eps, const auto& sig, double) {
    s.max_strain_deviation = std::max(s.max_strain_deviation, (eps - s.mean_strain).norm());
    s.max_stress_deviation = std::max(s.max_stress_deviation, (sig - s.mean_stress).norm());
  });
  s.max_strain_deviation =
      Utilities::MPI::max(s.max_strain_deviation, m_comm) / s.mean_strain.norm();
  s.max_stress_deviation =
      Utilities::MPI::max(s.max_stress_deviation, m_comm) / s.mean_stress.norm();
  return s;
}

template <int dim>
DisplacementError OrthotropicProblem<dim>::displacement_error(
    const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& exact) const {
  const Quadrature<dim> support_q(m_fe.get_unit_support_points());
  FEValues<dim> at_nodes(*m_mapping, m_fe, support_q, update_quadrature_points);
  const Quadrature<dim> fine = quadrature<dim>(m_cell_kind, m_settings.degree + 3);
  FEValues<dim> fe_values(*m_mapping, m_fe, fine,
                          update_values | update_quadrature_points | update_JxW_values);
  std::vector<types::global_dof_index> dofs(m_fe.n_dofs_per_cell());
  std::vector<Tensor<1, dim>> u_q(fine.size());
  double max_err = 0, max_u = 0, err2 = 0, norm2 = 0;
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    at_nodes.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i) {
      const double ue =
          exact(to_eigen(at_nodes.quadrature_point(i)))[m_fe.system_to_component_index(i).first];
      max_err = std::max(max_err, std::abs(m_ghosted(dofs[i]) - ue));
      max_u = std::max(max_u, std::abs(ue));
    }
    fe_values.reinit(cell);
    fe_values[FEValuesExtractors::Vector(0)].get_function_values(m_ghosted, u_q);
    for (unsigned int q = 0; q < fine.size(); ++q) {
      const Eigen::Vector3d ue = exact(to_eigen(fe_values.quadrature_point(q)));
      for (int c = 0; c < dim; ++c) {
        err2 += std::pow(u_q[q][c] - ue[c], 2) * fe_values.JxW(q);
        norm2 += ue[c] * ue[c] * fe_values.JxW(q);
      }
    }
  }
  DisplacementError e;
  e.max_nodal = Utilities::MPI::max(max_err, m_comm) / Utilities::MPI::max(max_u, m_comm);
  e.l2_relative = std::sqrt(Utilities::MPI::sum(err2, m_comm) / Utilities::MPI::sum(norm2, m_comm));
  return e;
}

template <int dim>
Eigen::Matrix3d OrthotropicProblem<dim>::mean_displacement_gradient(const wood::Box& box) const {
  FEValues<dim> fe_values(*m_mapping, m_fe, m_quadrature,
                          update_gradients | update_quadrature_points | update_JxW_values);
  std::vector<Tensor<2, dim>> grads(m_quadrature.size());
  Tensor<2, dim> sum;
  double volume = 0;
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    fe_values[FEValuesExtractors::Vector(0)].get_function_gradients(m_ghosted, grads);
    for (unsigned int q = 0; q < grads.size(); ++q)
      if (m_box.inside(box, to_eigen(fe_values.quadrature_point(q)))) {
        sum += grads[q] * fe_values.JxW(q);
        volume += fe_values.JxW(q);
      }
  }
  sum = Utilities::MPI::sum(sum, m_comm);
  volume = Utilities::MPI::sum(volume, m_comm);
  if (!(volume > 0)) throw std::invalid_argument("mean_displacement_gradient: empty box");
  Eigen::Matrix3d g;
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) g(i, j) = sum[i][j] / volume;
  return g;
}

template class OrthotropicProblem<3>;

}  // namespace fem_reference
