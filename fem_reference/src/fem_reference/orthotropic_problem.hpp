#pragma once
// Quasi-static small-strain orthotropic solid on a hexahedral mesh (structured for the scene's box,
// or a gmsh volume mesh; distributed with p4est) or a tetrahedral gmsh mesh (fully distributed),
// see mesh_from_scene.hpp, solved by Newton's method over load steps under load/displacement
// control (deal.II step-8/step-18/step-40/step-44 lineage). The class wires the parts together:
//   mesh_from_scene.hpp     the mesh
//   handles.hpp             supports and loads: selection, constraints, loads, measurement
//   scene_checks.hpp        the scene against the damage model and the linear back-end
//   linear_backend.hpp      assembled CG + AMG or matrix-free multigrid, chosen once
//   newton_iteration.hpp    Newton's method within a load step
//   load_step_control.hpp   adaptive load steps and cut-backs
//   energy_balance.hpp      external work
//   paraview_series.hpp     the ParaView output
// Assembly, the quadrature-point history and the queries on the final state are here.
#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/distributed/tria_base.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_vector.h>

#include <Eigen/Core>
#include <functional>
#include <memory>

#include "fem_reference/constitutive.hpp"
#include "fem_reference/energy_balance.hpp"
#include "fem_reference/handles.hpp"
#include "fem_reference/linear_backend.hpp"
#include "fem_reference/mesh_from_scene.hpp"
#include "fem_reference/newton_iteration.hpp"
#include "fem_reference/paraview_series.hpp"
#include "fem_reference/problem_settings.hpp"
#include "fem_reference/quadrature_point_data.hpp"
#include "fem_reference/run_result.hpp"
#include "fem_reference/scene_checks.hpp"
#include "fem_reference/verification_hooks.hpp"
#include "wood/scene.hpp"

namespace fem_reference {

template <int dim>
class OrthotropicProblem : private EquilibriumSystem {
  static_assert(dim == 3, "wood scenes are three-dimensional");

 public:
  /// `hooks`: loads and constraints no scene can express, for verification (tests only).
  OrthotropicProblem(const wood::Scene& scene, ProblemSettings settings, MPI_Comm comm,
                     VerificationHooks hooks = {});
  /// Meshes, solves all load steps, writes the ParaView series if settings.output_dir is set.
  RunResult run();

  // Queries on the final state (collective).
  FieldStatistics field_statistics() const { return field_statistics_of(false); }
  DisplacementError displacement_error(
      const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& exact) const;
  /// Volume mean of the displacement gradient du_i/dx_j over the quadrature points inside `box`
  /// (e.g. the mean rotation of a slab, for twist rates).
  Eigen::Matrix3d mean_displacement_gradient(const wood::Box& box) const;

 private:
  void make_grid();
  void setup_system();
  void setup_quadrature_point_history();
  /// Load stepping from the unloaded state to the full load (or a stop).
  void solve_load_path(double t_end);
  /// One load step, retried once with the secant tangent if the consistent one fails.
  bool solve_load_step(double time, double load_factor, StepRecord& record);
  /// The step converged: commit the history, record handles and energies, write the output.
  void accept_load_step(unsigned int step, double time, double load_factor, StepRecord& record);
  /// The scene's fem.end_of_test is met after the step just accepted (sets ended_by_test).
  bool test_has_ended(double load_factor);
  /// internal_only: rhs = -f_int (no loads), and the stored energy is summed into m_energy.
  void assemble_system(double time, double load_factor, bool with_matrix,
                       const dealii::AffineConstraints<double>& constraints,
                       bool internal_only = false);
  void record_state(double time, double load_factor, StepRecord& record);
  void record_energies(double time, double load_factor, StepRecord& record);
  /// Mean and spread of strain and stress: of the committed state, or (from_trial) of the
  /// converged step before its commit (record_state).
  FieldStatistics field_statistics_of(bool from_trial) const;
  void commit_history();
  /// The largest increment of any point's damage, trial over committed (global).
  double damage_increment() const;
  dealii::Point<dim> centre() const;

  // EquilibriumSystem, for the Newton iteration.
  void make_constraints(double time, double load_factor, bool increment) override;
  const dealii::AffineConstraints<double>& constraints() const override { return m_constraints; }
  void assemble(double time, double load_factor, bool with_tangent) override {
    assemble_system(time, load_factor, with_tangent, m_constraints);
  }
  const dealii::PETScWrappers::MPI::Vector& residual() const override { return m_system_rhs; }
  bool any_damage() const override { return m_any_damage; }
  bool consistent_tangent() const override { return m_model.consistent_tangent; }
  dealii::PETScWrappers::MPI::Vector& solution() override { return m_solution; }
  void update_ghosts() override { m_ghosted = m_solution; }

  MPI_Comm m_comm;
  const wood::Scene m_scene;
  const ProblemSettings m_settings;
  const VerificationHooks m_hooks;
  dealii::ConditionalOStream m_pcout;
  dealii::Timer m_wall;  // since the start of run()

  // The discretisation follows the file's cell kind (scene_cell_kind):
  //   hexahedra:  p4est, FESystem(FE_Q(degree), 3), MappingQ1, QGauss(degree + 1) in cells and
  //               on faces;
  //   tetrahedra: parallel::fullydistributed, FESystem(FE_SimplexP(degree), 3),
  //               MappingFE(FE_SimplexP(1)), QGaussSimplex(degree + 1) in cells and on faces.
  const CellKind m_cell_kind;
  std::unique_ptr<dealii::parallel::DistributedTriangulationBase<dim>> m_triangulation;
  dealii::FESystem<dim> m_fe;
  dealii::DoFHandler<dim> m_dof_handler;
  std::unique_ptr<dealii::Mapping<dim>> m_mapping;
  dealii::Quadrature<dim> m_quadrature;
  dealii::Quadrature<dim - 1> m_face_quadrature;
  Discretisation m_disc;  // references to the objects above
  SceneMesh m_mesh;       // physical groups and bounding box
  BoxMembership m_box;

  dealii::IndexSet m_locally_owned, m_locally_relevant;
  dealii::AffineConstraints<double> m_constraints;
  dealii::PETScWrappers::MPI::Vector m_solution;    // owned
  dealii::PETScWrappers::MPI::Vector m_ghosted;     // owned + ghosts, = m_solution
  dealii::PETScWrappers::MPI::Vector m_system_rhs;  // owned
  PointHistoryStorage m_qp_data;

  Handles m_handles;
  std::unique_ptr<LinearBackend> m_backend;  // chosen in setup_system
  std::unique_ptr<NewtonIteration> m_newton;
  ParaviewSeries m_output;
  ExternalWork m_work;

  DamageModel m_model;
  double m_dt = 0;            // pseudo-time increment of the current step (viscosity)
  bool m_any_damage = false;  // some point damaged or crushed at the last assembly with matrix
  double m_energy = 0;        // stored energy of the last internal_only assembly (global)
  RunResult m_result;
};

extern template class OrthotropicProblem<3>;

}  // namespace fem_reference
