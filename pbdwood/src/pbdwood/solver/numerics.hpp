#pragma once
// PBD numerics: the scene's `pbd` section resolved against a preset.
#include <string>

#include "wood/scene.hpp"

namespace pbdwood {

struct Numerics {
  std::string preset = "custom";
  /// How a step is solved: the global solver (global/global_solver.hpp: Newton on implicit
  /// Euler's minimisation, preconditioned CG) or Gauss-Seidel XPBD substeps (the kernels of
  /// constraints/, `iterations` sweeps per substep).
  enum class Method { global, gauss_seidel };
  Method method = Method::global;
  /// dynamic: implicit (global) or XPBD (Gauss-Seidel) time steps; statics: each frame is one
  /// load step, the equilibrium under that time's loads (global solver only).
  enum class Mode { dynamic, statics };
  Mode mode = Mode::dynamic;
  double tolerance = 1e-6;  ///< global solver: relative force residual of a converged step
  double spacing_m = 0.01;  ///< lattice spacing [m]
  double dt_s = 1e-3;       ///< frame step: output, progress and static load steps [s]
  /// Steps per frame: implicit steps (global), XPBD substeps (Gauss-Seidel; Macklin et al. 2019,
  /// "Small steps in physics simulation").
  int substeps = 10;
  int iterations = 2;  ///< Gauss-Seidel sweeps per substep
  /// Mass-proportional (Rayleigh alpha) damping rate c [1/s], >= 0: free velocities decay as
  /// exp(-c t) whatever dt_s and substeps are. Both solvers multiply the velocities of a step of
  /// length h by exp(-c h) in its prediction.
  double damping_per_s = 0.0;
  double jitter = 0.0;    ///< lattice jitter, fraction of spacing
  unsigned seed = 12345;  ///< seed of the sampling's random numbers (jitter, mesh filling)
  /// [-] at rest when kinetic energy <= rest_tolerance * elastic energy + 1e-30 J (Solver::at_rest)
  double rest_tolerance = 1e-6;
  /// Build the Voronoi fracture mesh and write it (prep: voronoi.vtu, run: a .vtu per frame).
  bool voronoi_mesh = false;
  /// Groups soften and cut where the failure criterion fails (solver/fracture.hpp; global solver
  /// only: the Gauss-Seidel rod kernels cannot cut rod edges).
  bool fracture = false;
  int rotation_iterations = 2;  ///< warm-started rotation extraction sweeps per group projection
  /// Rods solved whole per iteration (Deul et al. 2018) or constraint by constraint.
  enum class RodSolver { direct, gauss_seidel };
  RodSolver rod_solver = RodSolver::direct;

  double substep_s() const { return dt_s / substeps; }
  bool global() const { return method == Method::global; }
  const char* method_name() const { return global() ? "global" : "gauss-seidel"; }
  const char* mode_name() const { return mode == Mode::statics ? "static" : "dynamic"; }
};

/// Resolves presets ("interactive", "reference") and explicit overrides. Throws wood::SceneError
/// naming the scene file and key for an unknown preset.
Numerics resolve_numerics(const wood::Scene& scene);

}  // namespace pbdwood
