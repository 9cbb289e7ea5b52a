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

/// scenes/spruce-3pb.json's beam and rollers: spruce 500 x 50 x 50 mm, grain along the span, on
/// rollers 490 mm apart under its bottom face (the left one also held along x and y, the right
/// along y), with the given loads (a JSON array) and extra top-level members spliced in.
inline wood::Scene spruce_three_point(const std::string& loads, const std::string& members) {
  const std::string text =
      R"({"name": "spruce-3pb", "geometry": {"type": "box", "size": [0.5, 0.05, 0.05]},
      "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
      "material": {"preset": "sitka-spruce"},
      "supports": [
        {"name": "left", "type": "roller", "box": [[0.004, -1, -1], [0.006, 1, 0.006]], "normal": [0, 0, 1]},
        {"name": "left-x", "type": "roller", "box": [[0.004, -1, -1], [0.006, 1, 0.006]], "normal": [1, 0, 0]},
        {"name": "left-y", "type": "roller", "box": [[0.004, -1, -1], [0.006, 1, 0.006]], "normal": [0, 1, 0]},
        {"name": "right", "type": "roller", "box": [[0.494, -1, -1], [0.496, 1, 0.006]], "normal": [0, 0, 1]},
        {"name": "right-y", "type": "roller", "box": [[0.494, -1, -1], [0.496, 1, 0.006]], "normal": [0, 1, 0]}],
      "loads": )" +
      loads + ", " + members + "}";
  return wood::parse_scene(text, "spruce-3pb.json");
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
