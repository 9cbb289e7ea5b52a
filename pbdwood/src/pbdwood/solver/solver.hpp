#pragma once
// The PBD time stepper (Hädrich et al., "Interactive Wood Fracture", sec. 4, without fracture):
// per substep, predict with explicit Euler, project all constraints for a number of
// Gauss-Seidel iterations (colour by colour, each colour in parallel), then update velocities
// from the positional change (Müller et al. 2007; Macklin et al. 2016 XPBD; Macklin et al. 2019
// "Small steps in physics simulation").
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbdwood/constraints/rod_direct_solver.hpp"
#include "pbdwood/global/global_solver.hpp"
#include "pbdwood/model/model.hpp"
#include "pbdwood/solver/numerics.hpp"

namespace pbdwood {

/// Raised when the state stops being physical; what() names the step and the particle.
class BlowUpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Energies {
  double kinetic = 0;        ///< translational + rotational, particles and rod edges [J]
  double elastic = 0;        ///< sum of 1/2 C^T alpha^-1 C over every constraint [J]
  double external_work = 0;  ///< work done on the body by loads and gravity since t = 0 [J]
};

struct HandleState {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  ///< mean over the handle's particles [m]
  Eigen::Vector3d reaction = Eigen::Vector3d::Zero();  ///< force the handle exerts on the body [N]
};

/// The constraints that exert force on a set of particles (a handle's), so that its reaction is
/// summed over them alone rather than over every constraint of the model.
struct HandleConstraints {
  std::vector<int> particles;      ///< the handle's particles, sorted
  std::vector<int> stretch_shear;  ///< stretch-shear constraints with an end among them
  std::vector<int> groups;         ///< shape-matching groups with a member among them
};

/// How converged the global solver's steps were, per frame (summed over the frame's steps; the
/// residual is the frame's worst), and over the run.
struct ConvergenceLog {
  std::vector<int> newton_iterations, krylov_iterations;
  std::vector<double> relative_residual;
  int worst_newton = 0, worst_krylov = 0;  ///< of one step
  double worst_residual = 0;
  long steps = 0, unconverged_steps = 0;
  long preconditioner_setups = 0;
};

/// Finds the constraints acting on the particles of `handle` (one pass over the model).
HandleConstraints handle_constraints(const Model& model, const Handle& handle);

class Solver {
 public:
  /// Below this many particles the solver runs on one thread: a colour of a small model is a few
  /// microseconds of work, less than an OpenMP barrier costs, and spinning threads stall badly
  /// when the machine is shared (PositionBasedDynamics issue #172; docs/gauss-seidel.md).
  static constexpr int kParallelThreshold = 4000;
  /// The global solver's sweeps do more work per colour (a Hessian product per CG iteration),
  /// so two threads pay from fewer particles: the 1250-particle example ran its interactive
  /// preset 1.3 times faster on 2 threads than on 1 (benchmarks/bench_pbdwood.cpp).
  static constexpr int kGlobalParallelThreshold = 1000;

  Solver(Model& model, Numerics numerics);

  /// Advances one frame (numerics.dt_s = substeps substeps). Throws BlowUpError.
  void step();
  /// Static mode: solves the current load step again from the current state, for stiffnesses or
  /// a topology that changed since (fracture's staggered steps). Throws std::logic_error in
  /// dynamic mode, BlowUpError as step().
  void resolve_load_step();
  /// One substep of length h. Its results are step()'s to the last bit; what step() saves is
  /// writing, inside a step, the group multipliers that nothing reads (project()).
  void substep(double h);

  double time() const { return m_time; }
  long frame() const { return m_frame; }
  const Numerics& numerics() const { return m_numerics; }
  Model& model() { return m_model; }
  /// The rods grouped for the batched direct solve (built with the solver from the model's rods).
  const RodDirectBatches& rod_batches() const { return m_rod_batches; }
  const Model& model() const { return m_model; }

  Energies energies() const;
  /// Displacement and reaction of handle k, from the last substep's multipliers.
  HandleState handle_state(int k) const;
  /// Kinetic energy <= rest_tolerance * elastic energy + 1e-30 J (the floor for a body without
  /// strain energy): a ratio of energies, so the test does not depend on the body's size.
  bool at_rest() const;
  /// The global solver's convergence record (empty for Gauss-Seidel).
  const ConvergenceLog& convergence() const { return m_convergence; }
  /// Fracture's changes of topology (model/topology.hpp), which the solver's structures follow
  /// at a cost independent of the model's size (GlobalSolver::freeze_edge). Gauss-Seidel follows
  /// removed group members; its rod kernels do not know cut edges, so cut_rod_edge needs the
  /// global solver (std::logic_error otherwise). Each returns whether the model changed.
  bool remove_group_member(int g, int i);
  bool cut_rod_edge(int e);
  /// The global solver, or nullptr for Gauss-Seidel.
  const GlobalSolver* global_solver() const { return m_global.get(); }

 private:
  void apply_handles(double t_end);
  /// Puts the driven handles' particles at their prescribed positions at time t.
  void drive_handles(double t);
  /// One implicit step of length h with the global solver (h = 0: the equilibrium at m_time).
  void advance_global(double h);
  void record(const StepStats& s);
  void predict(double h);
  /// One substep of length h; keep_multipliers: every group multiplier is written (else only
  /// those that update_velocities reads; the others are stale until the next such substep).
  void advance(double h, bool keep_multipliers);
  void project(double h, bool keep_multipliers);
  void update_velocities(double h);
  void check_state() const;
  double kinetic_energy() const;
  void stabilise_edges();
  /// Projects every roller support's particles onto its plane, and every partial displacement
  /// load's particles onto their prescribed components at t_end (call from one thread).
  void project_rollers(bool first_iteration, double t_end);

  Model& m_model;
  Numerics m_numerics;
  double m_time = 0;
  long m_frame = 0;
  long m_substep = 0;
  double m_external_work = 0;
  double m_energy_bound = 0;
  bool m_parallel = false;
  std::vector<HandleConstraints> m_handle_constraints;  ///< per handle, for its reaction
  /// Per group: 1 if its multipliers are read every substep (displacement handles' reactions).
  std::vector<unsigned char> m_read_every_substep;
  /// Groups per batched shape-matching call, one per SIMD lane: kWideGroupBatch where the CPU has
  /// AVX-512 (wide_kernels_supported()), else kGroupBatch. Each lane computes its group with
  /// the same formulas in both, so they may differ in the last bits (FMA contraction); neither
  /// depends on the thread count.
  int m_group_lanes = kGroupBatch;
  RodDirectBatches m_rod_batches;  ///< rods, 4 per batched direct solve
  /// Per handle: a roller's or partial displacement load's multipliers summed over this
  /// substep's iterations, times their constraint directions [kg m].
  std::vector<Eigen::Vector3d> m_handle_impulse;
  bool m_has_rollers = false;
  Eigen::VectorXd m_edge_boost;  ///< stabilise_edges() scratch, one per rod edge (no allocation)
  std::unique_ptr<GlobalSolver> m_global;
  ConvergenceLog m_convergence;
  Eigen::Matrix3Xd m_static_force;  ///< loads of the last load step (static work, trapezoid rule)
};

/// Per-particle constraint forces (3xN) implied by the last Gauss-Seidel substep's multipliers
/// (throws std::logic_error for a model stepped by the global solver, which has none),
/// f = sum_j grad C_j lambda_j / h^2 (Macklin et al. 2016, sec. 4), with the shape-matching
/// centroid term so that every constraint's forces sum to zero.
Eigen::Matrix3Xd constraint_forces(const Model& model, double h);

/// sum_{i in on.particles} constraint_forces(model, h).col(i), visiting only the constraints of
/// `on` (the same forces, summed in a different order).
Eigen::Vector3d constraint_force_sum(const Model& model, double h, const HandleConstraints& on);

}  // namespace pbdwood
