#pragma once
// The example scene's clamped spruce cantilever, parametrised, and the Timoshenko deflection of
// the continuum problem it states (test_cantilever.cpp, test_global_solver.cpp).
#include <sstream>
#include <string>

#include "wood/beam_theory.hpp"
#include "wood/material.hpp"
#include "wood/scene.hpp"

namespace pbdwood::test {

struct Beam {
  double length = 0.5, depth = 0.05, width = 0.05;  // [m], load along -z (the T direction)
  double force = 50;                                // [N]
  double clamp = 0.01, load = 0.01;                 // thickness of the clamp and load regions [m]
  double ramp = 0.02;                               // load ramp [s]
};

/// The example scene with the given beam and numerics (ramp 0.02 s, then settling).
inline wood::Scene scene(const Beam& b, const std::string& pbd, double end_time) {
  std::ostringstream s;
  s << R"({"name": "cantilever", "geometry": {"type": "box", "size": [)" << b.length << ", "
    << b.width << ", " << b.depth
    << R"(]}, "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
      "material": {"preset": "sitka-spruce"},
      "supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [)"
    << b.clamp << R"(, 1, 1]]}],
      "loads": [{"name": "tip", "type": "force", "box": [[)"
    << b.length - b.load << R"(, -1, -1], [2, 1, 1]], "value": [0, 0, )" << -b.force
    << R"(], "ramp_s": )" << b.ramp << R"(}], "end_time_s": )" << end_time << R"(, "pbd": )" << pbd
    << "}";
  return wood::parse_scene(s.str(), "cantilever.json");
}

/// Timoshenko deflection of the continuum problem the scene states: the material in the clamp
/// box is held, the load is spread over the material in the load box (mean over it), E_L and
/// G_LT (load along T), shear factor 5/6 (wood/beam_theory.hpp).
inline double timoshenko(const Beam& b) {
  const wood::Material m = wood::material_preset("sitka-spruce");
  return wood::timoshenko_distributed_load_deflection(b.force, b.clamp, b.length - b.load, b.length,
                                                      m.elastic.E_L, m.elastic.G_LT,
                                                      {b.width, b.depth});
}

}  // namespace pbdwood::test
