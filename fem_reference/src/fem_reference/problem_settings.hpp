#pragma once
// Numerics of one FE run: what the scene's "fem" section resolves to. The tests' loads and
// constraints that no scene can express are VerificationHooks (verification_hooks.hpp).
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fem_reference/amg_cg_solver.hpp"
#include "wood/scene.hpp"

namespace fem_reference {

struct ProblemSettings {
  unsigned int degree = 2;              ///< FE_Q degree
  std::array<unsigned int, 3> cells{};  ///< hexahedra along x, y, z
  /// A skeleton's generated tetrahedral mesh: target edge [m] (1 / fem.cells_per_m); 0 otherwise.
  double skeleton_edge_m = 0;
  unsigned int load_steps = 10;    ///< equal pseudo-time steps over the load ramp
  LinearSolverSettings linear;     ///< CG + AMG
  double newton_tolerance = 1e-8;  ///< ||free residual|| <= tol * ||first residual of the step||
  /// The secant tangent of the damage model converges linearly: at the peak of the
  /// notched three-point bend (scenes/spruce-notched-3pb.json, 8 cells through the depth) one
  /// step needs 140 iterations to 1e-8, and 20 made the run stop at 0.245 mm, before the peak:
  /// halving the step does not help, since the tolerance is relative to the step's own first
  /// residual. Elastic steps take 1 iteration, so the cap only matters for damage.
  unsigned int max_newton_iterations = 200;
  /// The same cap with the consistent tangent, which converges quadratically: the converged
  /// steps of the notched beam (scenes/spruce-notched-3pb-gf90.json, 16 and 32 cells through the
  /// depth) take at most 6 iterations, while a step that fails cycles to the cap (a switch of
  /// the crack-closure side at some point, or a structural snap-back). 25 is four times what a
  /// converged step needs; the secant retry then gets the full max_newton_iterations.
  unsigned int max_newton_iterations_consistent = 25;
  /// Continuum damage on/off; unset = on when every strength and fracture energy of the material
  /// is positive (the presets), off otherwise (the elastic verification materials).
  std::optional<bool> damage;
  /// Cells whose centre lies in one of these boxes stay linear elastic (scene
  /// fem.elastic_regions): bearing zones standing in for steel plates.
  std::vector<wood::Box> elastic_regions;
  double viscosity_s = 0;  ///< Duvaut-Lions viscosity [s], scene fem.viscosity_s
  /// Newton tangent of the damage model, scene fem.tangent: false = secant C(d) (CG + AMG),
  /// true = consistent (finite-difference algorithmic tangent, constitutive.hpp; it needs the
  /// direct solver, linear.preconditioner = "mumps", which settings_from_scene then selects).
  /// A step that fails with it is retried once with the secant tangent before it is cut back
  /// (the secant iteration also converges across a structural snap-back, which Newton on the
  /// consistent tangent may not).
  bool consistent_tangent = false;
  /// Damage integration, scene fem.damage_integration: false = implicit, true = IMPL-EX
  /// (constitutive.hpp, item 7).
  bool implex = false;
  /// IMPL-EX: the largest increment of any point's damage in one load step (scene
  /// fem.damage_step). IMPL-EX lags the damage by one step, so the error of a point's stress in
  /// a step is at most about this fraction of its effective stress. A step that exceeds it twice
  /// over is cut back (down to min_step_fraction, where it is accepted), and the next step is
  /// scaled to meet it.
  double implex_damage_step = 0.1;
  /// Scene fem.end_of_test: the run ends, a success, once the named load's reaction has fallen
  /// to that fraction of its peak (the specimen has failed); unset = at the end of the path.
  std::optional<wood::EndOfTest> end_of_test;
  /// Adaptive load stepping: a step whose Newton iteration fails is halved, down to this fraction
  /// of the nominal step 1/load_steps; below it the run stops (last converged state written).
  double min_step_fraction = 1.0 / 1024;
  /// Newton iterations at or below which the next step may double again (up to the nominal).
  unsigned int easy_newton_iterations = 6;
  /// Newton iterations above which the next step is halved (down to min_step_fraction).
  unsigned int hard_newton_iterations = 12;
  /// Print a line per converged load step, cutbacks and retries (rank 0, stdout).
  bool progress = false;
  std::filesystem::path output_dir;  ///< ParaView series goes here; empty = none
};

/// Resolves the scene's "fem" section (all keys optional):
///   degree      default 2
///   cells_per_m default 4 / (smallest box edge), i.e. four cells across the thinnest side
///   load_steps  default 10
///   linear_solver default "amg"; "matrix_free" (elastic runs only, degree 1 or 2)
///   damage      default: on when the material has every strength and fracture energy
/// Cells per axis = max(1, round(edge * cells_per_m)). Throws wood::SceneError for values out of
/// range. With geometry.type "mesh" the .msh file sets the resolution and cells_per_m is refused.
/// With geometry.type "skeleton" the solid is meshed with tetrahedra of target edge
/// skeleton_edge_m = 1 / cells_per_m, default cells_per_m = k_skeleton_cells_per_radius / (least
/// radius of the segments); degree 1 or 2 and the assembled solver only (tetrahedra).
ProblemSettings settings_from_scene(const wood::Scene& scene);

/// Tetrahedron edges per least radius of a skeleton's generated mesh, by default: the curved
/// branch's tip displacement at this resolution is within 1 % of the finest mesh's
/// (fem_reference/README.md, "Skeletons").
inline constexpr double k_skeleton_cells_per_radius = 3.0;

}  // namespace fem_reference
