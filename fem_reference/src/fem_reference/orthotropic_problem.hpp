#pragma once
// Quasi-static small-strain orthotropic solid on a hexahedral mesh (structured for the scene's box,
// or a gmsh volume mesh, see mesh_from_scene.hpp),
// distributed with p4est, solved by Newton's method over load steps under load/displacement
// control (deal.II step-8/step-18/step-40/step-44 lineage).
//
// Loads and supports come from the scene's regions, boxes or gmsh physical groups (a surface
// group selects the DoFs of its faces, a volume group those of its cells; a force on a surface
// group is a uniform traction F/A, on a volume group a body force F/V over its cells):
//  - clamp: every DoF whose support point lies inside the box is fixed to zero;
//  - displacement load: every DoF inside the box follows ramp(t) * value (Dirichlet);
//  - force load: a body force, the semantics shared with pbdwood (decided by the project lead):
//    the total force ramp(t) * value is spread as a uniform force density b = F / V over the
//    material inside the box, where V = sum of JxW over the quadrature points inside the box (so
//    the discrete resultant is exactly F), integrated at those quadrature points only.
// A handle's displacement is, for Dirichlet handles, the mean over its DoFs (the imposed value),
// and for force handles the volume mean over the material in the box, (1/V) int u dV, which is
// work-conjugate to the resultant of the uniform density. Its reaction force is the force the
// handle exerts on the body: for Dirichlet handles the sum of (f_int - f_ext) over its DoFs, for
// force loads the applied force.
// Box membership is tested with a tolerance of 1e-9 x the largest box edge, so that a node that
// lies on a box face in exact arithmetic (x = 0.01 on a 0.005 grid) is inside whatever the
// rounding of its coordinate.
#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>

#include <Eigen/Core>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fem_reference/amg_cg_solver.hpp"
#include "fem_reference/constitutive.hpp"
#include "fem_reference/matrix_free_solver.hpp"
#include "fem_reference/mesh_from_scene.hpp"
#include "fem_reference/problem_settings.hpp"
#include "wood/scene.hpp"

namespace fem_reference {

/// Load-displacement history of one support or load; index 0 is the unloaded state.
struct HandleHistory {
  enum class Kind { clamp, roller, force, displacement };
  std::string name;
  Kind kind = Kind::clamp;
  std::vector<Eigen::Vector3d> displacement_m;
  std::vector<Eigen::Vector3d> reaction_force_N;
};

/// Volume statistics of the world-frame strain and stress over all quadrature points.
struct FieldStatistics {
  dealii::SymmetricTensor<2, 3> mean_strain, mean_stress;
  double max_strain_deviation = 0;  ///< max_q |eps_q - mean| (Frobenius) / |mean|
  double max_stress_deviation = 0;  ///< same for stress
  double volume = 0;
};

struct StepRecord {
  double time_s = 0;                   ///< pseudo time of the step (scene time axis)
  unsigned int newton_iterations = 0;  ///< linear solves in this step
  unsigned int linear_iterations = 0;  ///< CG iterations summed over them
  double residual = 0;                 ///< final relative free residual
  double load_factor = 0;              ///< fraction of the load path reached
  /// Energy balance: W = sum over steps of (f_int,n + f_int,n+1)/2 . (u_n+1 - u_n) (trapezoid;
  /// at equilibrium f_int = loads + reactions, so this is the work of every external force),
  /// Psi = int 1/2 sigma : eps dV (stored energy of the secant damage model), D = W - Psi.
  double external_work_J = 0, elastic_energy_J = 0, dissipated_energy_J = 0;
  double max_damage = 0;  ///< largest damage variable at any point
  FieldStatistics stats;  ///< only with ProblemSettings::record_field_statistics
};

struct RunResult {
  std::vector<HandleHistory> handles;  ///< supports first, then loads, scene order
  std::vector<StepRecord> steps;       ///< index 0 is the unloaded state
  unsigned long long dofs = 0, cells = 0;
  unsigned int ranks = 0, load_steps = 0;
  unsigned int newton_iterations = 0, linear_iterations = 0;
  double wall_time_s = 0, assembly_s = 0, amg_setup_s = 0, cg_solve_s = 0;
  /// Matrix-free solver only: MatrixFree data, C per point, fine diagonal; amg_setup_s then holds
  /// the rest of the multigrid set-up (Q1 level and matrix, GAMG, transfer, Chebyshev).
  double operator_setup_s = 0;
  double setup_s = 0;      ///< mesh, DoFs, sparsity pattern, handles, quadrature-point data
  bool damage = false;     ///< the damage model was active
  bool fractured = false;  ///< some point's damage reached 0.99 (a fully softened band)
  bool stopped = false;    ///< the load path was not completed (step size below the minimum)
  std::string stop_message;
  unsigned int cutbacks = 0;        ///< load steps halved after a failed Newton iteration
  unsigned int secant_retries = 0;  ///< consistent-tangent steps retried with the secant one
  const HandleHistory& handle(const std::string& name) const;
};

struct DisplacementError {
  double max_nodal = 0;  ///< max over DoFs |u_h - u| / max |u|
  double l2_relative = 0;
};

template <int dim>
class OrthotropicProblem {
  static_assert(dim == 3, "wood scenes are three-dimensional");

 public:
  OrthotropicProblem(const wood::Scene& scene, ProblemSettings settings, MPI_Comm comm);
  /// Meshes, solves all load steps, writes the ParaView series if settings.output_dir is set.
  RunResult run();

  // Queries on the final state (collective).
  FieldStatistics field_statistics() const;
  DisplacementError displacement_error(
      const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& exact) const;
  /// Volume mean of the displacement gradient du_i/dx_j over the quadrature points inside `box`
  /// (e.g. the mean rotation of a slab, for twist rates).
  Eigen::Matrix3d mean_displacement_gradient(const wood::Box& box) const;

 private:
  struct QuadraturePointData {
    PointHistory committed, trial;
  };
  struct DirichletHandle {
    std::size_t handle;  // index into RunResult::handles
    Eigen::Vector3d value = Eigen::Vector3d::Zero();
    const wood::Load* load = nullptr;                      // nullptr for clamps
    const wood::Box* box = nullptr;                        // nullptr for a physical group region
    std::set<dealii::types::global_dof_index> group_dofs;  // physical group: its DoFs (relevant)
    int component = -1;  // roller: the one fixed component (0, 1, 2); -1 = all (clamp, load)
    std::vector<dealii::types::global_dof_index> dofs;  // locally relevant
  };
  struct ForceHandle {
    std::size_t handle;
    const wood::Load* load;
    /// Verification hook only (ProblemSettings::surface_loads): uniform traction on the boundary
    /// faces whose centre is in the box instead of the body force.
    bool surface = false;
    int volume_tag = -1;  // physical volume group: body force over the cells with this material_id
    std::vector<std::pair<typename dealii::DoFHandler<dim>::active_cell_iterator, unsigned int>>
        faces;           // surface loads: locally owned (cell, face)
    double measure = 0;  // global: volume V of the selected material, or face area A [m^3 | m^2]
  };
  bool inside(const wood::Box& box, const Eigen::Vector3d& x) const;
  /// Whether a quadrature point x of `cell` carries the body force of `f`.
  template <class Cell>
  bool in_load(const ForceHandle& f, const Cell& cell, const Eigen::Vector3d& x) const {
    return f.volume_tag >= 0 ? cell->material_id() == static_cast<unsigned int>(f.volume_tag)
                             : inside(f.load->box, x);
  }
  /// The named physical group of the mesh, or a SceneError naming `key`.
  PhysicalGroup physical_group(const std::string& name, const std::string& key) const;

  void make_grid();
  void setup_system();
  void setup_quadrature_point_history();
  void collect_handles();
  void make_constraints(double time, double load_factor, bool increment);
  /// internal_only: rhs = -f_int (no loads), and the stored energy is summed into m_energy.
  void assemble_system(double time, bool with_matrix,
                       const dealii::AffineConstraints<double>& constraints,
                       bool internal_only = false);
  LinearSolveInfo solve_linear_system();
  /// Matrix-free operator and p-multigrid from the current constraints (their set is fixed).
  void setup_matrix_free();
  bool solve_load_step(unsigned int step, double time, double load_factor, StepRecord& record);
  void record_handles(double time, StepRecord& record);
  void commit_history();
  void output_results(unsigned int step, double time);
  std::vector<dealii::PETScWrappers::MPI::Vector> rigid_body_modes() const;

  MPI_Comm m_comm;
  const wood::Scene m_scene;
  const ProblemSettings m_settings;
  dealii::ConditionalOStream m_pcout;

  dealii::parallel::distributed::Triangulation<dim> m_triangulation;
  dealii::FESystem<dim> m_fe;
  dealii::DoFHandler<dim> m_dof_handler;
  dealii::MappingQ1<dim> m_mapping;
  dealii::QGauss<dim> m_quadrature;
  dealii::QGauss<dim - 1> m_face_quadrature;

  dealii::IndexSet m_locally_owned, m_locally_relevant;
  dealii::AffineConstraints<double> m_constraints;
  dealii::PETScWrappers::MPI::SparseMatrix m_system_matrix;
  dealii::PETScWrappers::MPI::Vector m_solution;            // owned
  dealii::PETScWrappers::MPI::Vector m_ghosted;             // owned + ghosts, = m_solution
  dealii::PETScWrappers::MPI::Vector m_system_rhs;          // owned
  dealii::PETScWrappers::MPI::Vector m_previous_increment;  // solution change of the last step
  /// Rigid-body modes for GAMG, computed at its first set-up (the mesh is fixed within a run).
  std::vector<dealii::PETScWrappers::MPI::Vector> m_near_null_space;
  AmgCgSolver m_solver;
  /// fem.linear_solver "matrix_free": never assembles the matrix (m_system_matrix stays empty).
  bool m_matrix_free = false;
  MatrixFreeSolver m_mf_solver;
  dealii::CellDataStorage<typename dealii::Triangulation<dim>::cell_iterator, QuadraturePointData>
      m_qp_data;

  std::vector<DirichletHandle> m_dirichlet;
  // Vector component (x, y, z) of every locally relevant DoF, built once in setup_system.
  std::map<dealii::types::global_dof_index, unsigned int> m_dof_component;
  std::vector<ForceHandle> m_forces;
  // Boundary-displacement hook and point constraints: DoF, prescribed value at full load.
  std::vector<std::pair<dealii::types::global_dof_index, double>> m_hook_dofs;
  // Surface-traction hook: locally owned active cell index -> (face, index into the hook list).
  std::map<unsigned int, std::vector<std::pair<unsigned int, std::size_t>>> m_traction_faces;
  std::map<std::string, PhysicalGroup> m_groups;  // gmsh physical names of a mesh geometry
  Eigen::Vector3d m_bbox_lo = Eigen::Vector3d::Zero(), m_bbox_hi = Eigen::Vector3d::Zero();
  double m_extent = 1;       // largest edge of the mesh's bounding box [m] (tolerances)
  double m_load_factor = 0;  // of the step being solved or recorded (surface-traction hook)

  double m_residual_scale = 0;  // largest first residual of any step so far
  DamageModel m_model;
  double m_dt = 0;            // pseudo-time increment of the current step (viscosity)
  bool m_any_damage = false;  // some point damaged at the last assembly with matrix (global)
  double m_energy = 0;        // stored energy of the last internal_only assembly (global)
  double m_work = 0;          // external work so far
  bool m_work_started = false;
  dealii::PETScWrappers::MPI::Vector m_f_int_prev, m_u_prev;
  RunResult m_result;
  std::vector<std::pair<double, std::string>> m_times_and_names;  // series.pvd records
};

extern template class OrthotropicProblem<3>;

}  // namespace fem_reference
