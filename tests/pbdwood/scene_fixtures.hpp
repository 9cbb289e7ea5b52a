#pragma once
// Scenes written in code for tests, in the same JSON the program reads.
#include <string>

#include "pbdwood/solver/numerics.hpp"
#include "wood/scene.hpp"

namespace pbdwood::test {

/// A box beam of spruce from the origin to `size`, fibres along x, with the given extra
/// top-level JSON members (supports, loads, gravity, pbd...) spliced in.
inline wood::Scene beam_scene(const std::string& size, const std::string& members) {
  const std::string text = R"({"name": "test-beam", "geometry": {"type": "box", "size": )" + size +
                           R"(}, "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},)"
                           R"( "material": {"preset": "sitka-spruce"}, )" +
                           members + "}";
  return wood::parse_scene(text, "test-beam.json");
}

/// Gauss-Seidel (XPBD) numerics at 1 cm spacing (no jitter, the default frame) with the given
/// substeps and iterations.
inline Numerics numerics(int substeps, int iterations) {
  Numerics n;
  n.method = Numerics::Method::gauss_seidel;
  n.spacing_m = 0.01;
  n.substeps = substeps;
  n.iterations = iterations;
  return n;
}

}  // namespace pbdwood::test
