#pragma once
// Newton's method for one load step of the quasi-static problem, on the increment du: in the
// first iteration the constrained DoFs jump from their current values to the targets of the step
// (inhomogeneous constraints on du); after that du vanishes there. The iteration stops when
// ||free residual|| <= tolerance * ||first residual of the step||. From the second increment on
// (du = 0 at the constrained DoFs), an increment that raises the residual norm is backtracked:
// du is halved until ||r(u + s du)|| < ||r(u)||, at most line_search_halvings times, and the best
// s tried is kept (residual-based backtracking line search, Nocedal & Wright 2006, Numerical
// Optimization, sec. 3.1 and 11.5, with the merit function ||r||). A failed step (too many
// iterations, divergence, CG failure) restores the start of the step, so it can be retried
// smaller: the committed quadrature-point history is never touched here.
#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_vector.h>
#include <mpi.h>

#include "fem_reference/linear_backend.hpp"
#include "fem_reference/run_result.hpp"

namespace fem_reference {

/// What the Newton iteration needs of the discrete problem.
class EquilibriumSystem {
 public:
  virtual ~EquilibriumSystem() = default;
  /// Refills constraints() for the increment (Handles::make_constraints).
  virtual void make_constraints(double time, double load_factor, bool increment) = 0;
  virtual const dealii::AffineConstraints<double>& constraints() const = 0;
  /// residual() = f_ext - f_int at the current iterate, condensed by constraints(); with
  /// `with_tangent` also the tangent into the back-end's matrix.
  virtual void assemble(double time, double load_factor, bool with_tangent) = 0;
  virtual const dealii::PETScWrappers::MPI::Vector& residual() const = 0;
  /// Some point was damaged or crushed at the last assembly with the tangent (global): the
  /// tangent is no longer the elastic one.
  virtual bool any_damage() const = 0;
  /// The damage model's tangent is the consistent one (ProblemSettings::consistent_tangent).
  virtual bool consistent_tangent() const = 0;
  virtual dealii::PETScWrappers::MPI::Vector& solution() = 0;  ///< locally owned
  /// Copies solution() into its ghosted counterpart, which assembly reads.
  virtual void update_ghosts() = 0;
};

struct NewtonSettings {
  double tolerance = 1e-8;
  unsigned int max_iterations = 200;            ///< secant tangent
  unsigned int max_iterations_consistent = 25;  ///< consistent tangent
  unsigned int line_search_halvings = 4;        ///< 0 = full Newton steps only
};

class NewtonIteration {
 public:
  NewtonIteration(NewtonSettings settings, LinearBackend& backend,
                  const dealii::ConditionalOStream& progress);
  /// Before the first step: no previous increment, no residual scale.
  void reinit(const dealii::IndexSet& locally_owned, MPI_Comm comm);
  /// Solves the step to (time, load_factor); adds iterations to `record` and wall times to
  /// `totals`. False (the start of the step restored) if it failed.
  bool solve_step(EquilibriumSystem& system, double time, double load_factor, StepRecord& record,
                  RunResult& totals);

 private:
  /// The first increment of a step starts CG from the previous step's increment, which equal
  /// load steps on a linear problem make exact (CG then stops at once); zero if that is worse.
  void predict(dealii::PETScWrappers::MPI::Vector& du,
               const dealii::PETScWrappers::MPI::Vector& rhs);
  /// Without a matrix to lift the jump of the prescribed values into the right-hand side with,
  /// the jump goes into the iterate, and the rest is solved for with du = 0 there (the same
  /// increment for the linear elastic tangent, the only one such a back-end takes).
  void move_jump_into_iterate(EquilibriumSystem& system, double time, double load_factor);

  NewtonSettings m_settings;
  LinearBackend& m_backend;
  const dealii::ConditionalOStream& m_progress;
  dealii::IndexSet m_locally_owned;
  MPI_Comm m_comm = MPI_COMM_NULL;
  double m_residual_scale = 0;  ///< largest first residual of any step so far
  dealii::PETScWrappers::MPI::Vector m_previous_increment;  ///< solution change of the last step
};

}  // namespace fem_reference
