#pragma once
// The global solver: each time step of implicit Euler solved as one minimisation over all
// positions and orientations (Martin et al. 2011, "Example-based elastic materials", the
// variational form; Gast et al. 2015, "Optimization integrator for large time steps"):
//
//   x_{n+1} = argmin  1/(2 h^2) |x - x~|_M^2 + U(x) - f . x,   x~ = x_n + h v_n (damped),
//
// with the rotational inertia 1/(2 h^2) I |2 Im(q conj(q~))|^2 likewise, U the compliance energy
// of every constraint (global/elastic_terms.hpp) and f the external loads and gravity. The
// static mode drops the inertia (h -> infinity) and finds the equilibrium U'(x) = f.
//
// Newton's method on this objective: each iteration solves H dx = -g, H the Gauss-Newton
// Hessian plus M / h^2, by preconditioned CG (global/preconditioner.hpp) to a relative tolerance
// that tightens as the Newton residual falls, then a backtracking line search on the objective
// keeps every step a descent step (so the solve is stable for any h). Why the primal form and
// not XPBD's dual (multiplier) system: the model has about 17 shape-matching rows per particle
// and 6 DoF, so the dual system is 17 times larger and singular up to the tiny compliances of
// wood (alpha / h^2), while the primal system is well posed and its stiff low modes are what a
// coarse space captures.
//
// Clamped and driven particles and fixed rod frames are not unknowns; rollers and ground
// contacts constrain the normal component of a particle (FreeDofs). The residual is measured as
// |g| with rotational components divided by the lattice spacing (force units throughout), relative
// to the step's force scale |f| + |U'(x~)| + |M (x~ - x_n)| / h^2 (all on the free DoFs), with
// an absolute floor at round-off (the force that strains a cell by 1e-12).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "pbdwood/global/dofs.hpp"
#include "pbdwood/global/elastic_terms.hpp"
#include "pbdwood/global/preconditioner.hpp"
#include "pbdwood/model/model.hpp"

namespace pbdwood {

struct GlobalSettings {
  double tolerance = 1e-6;  ///< Newton: relative residual at which a step is converged
  int max_newton_iterations = 30;
  int max_krylov_iterations = 400;  ///< per Newton iteration
  Preconditioner::Kind preconditioner = Preconditioner::Kind::rod_lines;
  int block_cells = 3;         ///< coarse blocks of block_cells^3 lattice cells
  bool affine_blocks = false;  ///< coarse blocks also deform homogeneously (12 DoF, not 6)
  /// The preconditioner is rebuilt when a CG solve takes more than this factor times the most
  /// iterations of the first five solves after the last set-up (its factor ages as the body
  /// rotates or fractures), and always after a change of h.
  double rebuild_factor = 3.0;
};

struct StepStats {
  int newton_iterations = 0;
  int krylov_iterations = 0;     ///< summed over the step's Newton iterations
  double relative_residual = 0;  ///< at the end of the step
  bool converged = false;
  bool preconditioner_rebuilt = false;
};

class GlobalSolver {
 public:
  GlobalSolver(Model& model, GlobalSettings settings, bool parallel);

  /// One implicit Euler step of length h (h <= 0: the static equilibrium) from the current
  /// state, with x~ predicted from the current velocities damped by exp(-damping_rate h) and the
  /// external forces in particles.force plus gravity. On return the model holds x_{n+1}; the
  /// caller updates the velocities. Kinematic particles must already be at their end-of-step
  /// positions, the constrained components of the rollers' and partial displacement loads'
  /// particles at their end-of-step values (the prediction keeps them), and x_prev, q_prev
  /// (particles and edges) hold the step's start.
  StepStats solve(double h, double damping_rate);

  /// The force handle k (a clamp, driven load or roller) exerts on the body at the last solution
  /// [N]: for kinematic particles dU/dx summed over them, for a roller or a partial displacement
  /// load the constrained components of the residual (zero along the free axes). Zero for force
  /// loads (their force is the load).
  Eigen::Vector3d reaction(int k) const;
  /// dU/dx summed over handle k's particles at the last solution: for kinematic particles the
  /// force their handle exerts on the body [N].
  const Eigen::Vector3d& elastic_force_on_handle(int k) const {
    return m_handle_force[static_cast<std::size_t>(k)];
  }
  /// The normal force each sliding particle's constraint carries at the last solution [N].
  const std::vector<double>& sliding_force() const { return m_sliding_force; }
  const FreeDofs& free_dofs() const { return m_free; }
  const Preconditioner& preconditioner() const { return m_precond; }
  /// Bytes the solver holds beyond the model: workspace vectors, linearisation, preconditioner.
  std::size_t memory_bytes() const;
  /// Whether solve() has run (the groups' rotations are then the polar ones of the state).
  bool solved() const { return m_solved; }
  /// Marks the preconditioner stale: the next solve rebuilds it.
  void invalidate() { m_rebuild = true; }
  /// Follows a cut of rod edge e (model/topology.hpp): its frame is no longer a DoF. Nothing else
  /// needs to change for a cut or a removed group member: the terms are evaluated from the
  /// model, and the preconditioner, built for the model before the change, is still symmetric
  /// positive definite on the free DoFs, so CG converges with it to the new model's answer;
  /// it is rebuilt when CG slows down past rebuild_factor. O(1).
  void freeze_edge(int e) { m_free.edge[e] = 0; }

 private:
  double objective(double h) const;  ///< of the current state (groups linearised)
  /// g = the objective's gradient on the free DoFs; with `scale`, also the step's force scale.
  void gradient(double h, Eigen::VectorXd& g, double* scale = nullptr);
  void hessian_product(double h, const Eigen::VectorXd& v, Eigen::VectorXd& out) const;
  double residual_norm(const Eigen::VectorXd& g) const;
  int conjugate_gradient(double h, const Eigen::VectorXd& b, Eigen::VectorXd& x, double rtol);
  void save_state();
  void restore_state();
  void add_ground_contacts();

  Model& m_model;
  GlobalSettings m_settings;
  bool m_parallel;
  DofLayout m_dofs;
  FreeDofs m_free;
  /// The first entries of m_free.sliding are the handles' (rollers, partial displacement loads),
  /// the rest the step's ground contacts.
  std::size_t m_roller_count = 0;
  std::vector<double> m_sliding_target;  ///< the handles' entries: n . (x - X) of the step [m]
  GroupLinearisation m_lin;
  Preconditioner m_precond;
  bool m_rebuild = true;
  bool m_solved = false;
  double m_setup_h = -1;
  int m_reference_krylov = 0;
  int m_solves_since_setup = 0;
  // The step's prediction: x~, q~ per particle and edge.
  Eigen::Matrix3Xd m_x_pred;
  std::vector<Eigen::Quaterniond> m_q_pred, m_edge_pred;
  double m_length_scale = 1;  ///< lattice spacing, for the rotational residual [m]
  // Saved state for the line search.
  Eigen::Matrix3Xd m_x_saved;
  std::vector<Eigen::Quaterniond> m_q_saved, m_edge_saved, m_rot_saved;
  Eigen::VectorXd m_g, m_step, m_cg_r, m_cg_d, m_cg_zAp;  ///< workspace
  /// Per handle, dU/dx summed over its particles at the last gradient [N].
  std::vector<Eigen::Vector3d> m_handle_force;
  std::vector<double> m_sliding_force;
};

}  // namespace pbdwood
