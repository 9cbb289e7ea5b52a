#include "pbdwood/solver/numerics.hpp"

#include <cmath>

namespace pbdwood {

namespace {
// The presets' damping rates, written as the fraction of velocity they remove per millisecond:
// exp(-c * 1 ms) = 1 - fraction, so c = -ln(1 - fraction) / 1 ms.
double rate_removing_per_ms(double fraction) { return -std::log(1.0 - fraction) / 1e-3; }
const double light_damping_per_s = rate_removing_per_ms(0.05);   // 51.29 1/s
const double strong_damping_per_s = rate_removing_per_ms(0.20);  // 223.14 1/s
}  // namespace

Numerics resolve_numerics(const wood::Scene& scene) {
  Numerics n;
  const wood::PbdSection pbd = scene.pbd.value_or(wood::PbdSection{});
  if (pbd.solver && *pbd.solver == "gauss-seidel") n.method = Numerics::Method::gauss_seidel;
  if (pbd.mode && *pbd.mode == "static") {
    if (!n.global())
      throw wood::SceneError(scene.file.string() +
                             ": pbd.mode: \"static\" needs the global solver (pbd.solver "
                             "\"global\"); Gauss-Seidel substeps only step in time");
    n.mode = Numerics::Mode::statics;
  }
  if (pbd.preset) {
    n.preset = *pbd.preset;
    if (n.preset != "interactive" && n.preset != "reference")
      throw wood::SceneError(scene.file.string() + ": pbd.preset: unknown preset '" + n.preset +
                             "' (known: interactive, reference)");
    const bool interactive = n.preset == "interactive";
    if (n.global()) {
      // Implicit steps are stable for any h, so a preset picks h for the motion it must resolve
      // and the tolerance for the accuracy it must reach (docs/solver.md, "Numerics presets").
      //  - interactive: one step per 60 Hz frame, tolerance 1e-3 (the settled deflection within
      //    2e-4 of converged on the example beams; 1e-2 leaves 0.9 %);
      //  - reference: 0.1 ms steps, converged in h for the first bending modes of the example
      //    beams (periods of a few ms), tolerance 1e-6.
      if (interactive) {
        n.dt_s = 1.0 / 60.0;
        n.substeps = 1;
        n.damping_per_s = light_damping_per_s;
        n.tolerance = 1e-3;
      } else {
        n.dt_s = 1e-3;
        n.substeps = 10;
        n.damping_per_s = strong_damping_per_s;
        n.tolerance = 1e-6;
      }
    } else if (interactive) {
      // 60 frames per second with 0.28 ms substeps: the largest substep found stable under a
      // sudden load on the example beam (0.56 ms blows up), one iteration (two gain energy at
      // large substeps). Far softer than converged: docs/gauss-seidel.md gives the figures.
      n.dt_s = 1.0 / 60.0;
      n.substeps = 60;
      n.iterations = 1;
      n.damping_per_s = light_damping_per_s;
    } else {
      // 3.3 us substeps keep every shape-matching axis in XPBD's compliant regime (kappa h^2 <
      // 0.06 for spruce at 1 cm) and rods are solved directly; two iterations bring the static
      // deflection within 1% of four. The strong damping (zeta ~ 0.1 on the first bending mode
      // of the example) only shortens settling; statics do not depend on it.
      n.dt_s = 1e-3;
      n.substeps = 300;
      n.iterations = 2;
      n.damping_per_s = strong_damping_per_s;
    }
  }
  if (pbd.spacing_m) n.spacing_m = *pbd.spacing_m;
  if (pbd.dt_s) n.dt_s = *pbd.dt_s;
  if (pbd.substeps) n.substeps = *pbd.substeps;
  if (pbd.iterations) n.iterations = *pbd.iterations;
  if (pbd.damping_per_s) n.damping_per_s = *pbd.damping_per_s;
  if (pbd.jitter) n.jitter = *pbd.jitter;
  if (pbd.seed) n.seed = static_cast<unsigned>(*pbd.seed);
  if (pbd.rest_tolerance) n.rest_tolerance = *pbd.rest_tolerance;
  if (pbd.tolerance) n.tolerance = *pbd.tolerance;
  if (pbd.voronoi_mesh) n.voronoi_mesh = *pbd.voronoi_mesh;
  if (pbd.fracture) n.fracture = *pbd.fracture;
  if (n.fracture && !n.global())
    throw wood::SceneError(scene.file.string() +
                           ": pbd.fracture: needs pbd.solver \"global\"; the Gauss-Seidel rod "
                           "kernels cannot cut rod edges");
  // A run is counted in frames (long); more than 1e9 of them is a mistake in the scene.
  const double frames = scene.end_time_s / n.dt_s;
  if (!(frames <= 1e9))
    throw wood::SceneError(scene.file.string() + ": pbd.dt_s: " + std::to_string(n.dt_s) +
                           " s makes end_time_s " + std::to_string(scene.end_time_s) + " s " +
                           std::to_string(frames) + " frames (at most 1e9)");
  return n;
}

}  // namespace pbdwood
