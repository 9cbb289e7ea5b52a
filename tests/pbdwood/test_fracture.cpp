// Fracture of the shape-matching groups (pbdwood/solver/fracture.hpp): the links a cut removes,
// the fragments it leaves, and bars pulled along and across the grain until they break.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/fracture.hpp"
#include "pbdwood/solver/solver.hpp"
#include "scene_fixtures.hpp"

namespace pbdwood {
namespace {

using Eigen::Vector3d;

/// A spruce bar 100 x 20 x 20 mm at 5 mm spacing, along x, necked to 20 x 10 mm over its middle
/// 40 mm (a dog bone, so that it breaks away from the grips), gripped over its last 6 mm at each
/// end: the left grip clamped, the right one pulled along x to `pull` [m] over 1 s in 200 static
/// load steps. `fibres` gives the L and R directions.
wood::Scene tension_bar(const std::string& fibres, double pull) {
  return wood::parse_scene(
      R"({"name": "tension-bar", "geometry": {"type": "box", "size": [0.1, 0.02, 0.02]},
          "fibers": {"type": "uniform", )" +
          fibres + R"(}, "material": {"preset": "sitka-spruce"},
          "supports": [{"name": "grip", "type": "clamp", "box": [[-1, -1, -1], [0.006, 1, 1]]}],
          "loads": [{"name": "pull", "type": "displacement", "box": [[0.094, -1, -1], [1, 1, 1]],
                     "value": [)" +
          std::to_string(pull) + R"(, 0, 0], "ramp_s": 1.0}],
          "gravity": [0, 0, 0], "end_time_s": 1.0,
          "pbd": {"spacing_m": 0.005, "mode": "static", "dt_s": 0.005, "fracture": true}})",
      "tension-bar.json");
}

const char* kAlongGrain = R"("L": [1, 0, 0], "R": [0, 1, 0])";
const char* kAcrossGrain = R"("L": [0, 1, 0], "R": [1, 0, 0])";

struct Broken {
  double peak_force = 0;  ///< the largest reaction of the pulled grip [N]
  std::vector<FractureEvent> events;
  int fragments = 0;
  Eigen::Matrix3Xd x;
  double area = 0;  ///< the bar's section [m^2]
  wood::Material material;
};

/// Runs the scene to its end with fracture, as `pbdwood run` does.
Broken pull_apart(const wood::Scene& scene) {
  const Numerics numerics = resolve_numerics(scene);
  Model model = build_lattice_model(scene, numerics);
  Solver solver(model, numerics);
  Fracture fracture(model);
  Broken out;
  int pull = 0;
  while (model.handles[static_cast<std::size_t>(pull)].name != "pull") ++pull;
  const long frames = std::lround(scene.end_time_s / numerics.dt_s);
  for (long f = 0; f < frames; ++f) {
    solver.step();
    fracture.update(solver);
    out.peak_force = std::max(out.peak_force, solver.handle_state(pull).reaction.norm());
  }
  out.events = fracture.events();
  out.fragments = count_fragments(model);
  out.x = model.particles.x;
  out.area = 0.02 * 0.02;
  out.material = model.material;
  return out;
}

TEST(Fracture, TensionParallelToTheGrainBreaksAcrossItAtTheStrength) {
  // Pulled along L, the bar carries sigma_L = f_t0 over its section at the peak: F = f_t0 A.
  // 15 %: the lattice's stiffness mapping and the strain concentration where the grips end.
  const Broken b = pull_apart(tension_bar(kAlongGrain, 0.0015));
  const double expected = b.material.strength.f_t0 * b.area;
  std::cout << "  peak " << b.peak_force << " N against f_t0 A = " << expected << " N; "
            << b.events.size() << " groups cut, " << b.fragments << " fragments\n";
  EXPECT_NEAR(b.peak_force, expected, 0.15 * expected);
  ASSERT_FALSE(b.events.empty());
  for (const FractureEvent& e : b.events) std::cout << "    t " << e.time_s << " mode " << e.mode << " at " << e.point.transpose() << " n " << e.normal.transpose() << "\n";
  for (const FractureEvent& e : b.events) {
    EXPECT_EQ(e.mode, softening_fibre);
    EXPECT_NEAR(std::abs(e.normal.x()), 1.0, 1e-12);  // the crack runs across the grain
  }
  EXPECT_GE(b.fragments, 2);
}

TEST(Fracture, TensionAcrossTheGrainSplitsAlongItAtTheRatioOfTheStrengths) {
  // Pulled along R, the bar splits along the grain (crack normal R) at f_t90 A; against the
  // parallel bar, in the ratio f_t90 / f_t0 within 30 %.
  const Broken along = pull_apart(tension_bar(kAlongGrain, 0.0015));
  const Broken across = pull_apart(tension_bar(kAcrossGrain, 0.0008));
  const double expected = across.material.strength.f_t90 * across.area;
  std::cout << "  peak " << across.peak_force << " N against f_t90 A = " << expected << " N; "
            << across.events.size() << " groups cut, " << across.fragments << " fragments\n";
  ASSERT_FALSE(across.events.empty());
  for (const FractureEvent& e : across.events) {
    EXPECT_EQ(e.mode, softening_matrix);
    EXPECT_NEAR(std::abs(e.normal.x()), 1.0, 1e-12);  // R is along x: the split runs along L
  }
  EXPECT_GE(across.fragments, 2);
  const double ratio = across.peak_force / along.peak_force;
  const double strengths = across.material.strength.f_t90 / across.material.strength.f_t0;
  EXPECT_NEAR(ratio / strengths, 1.0, 0.3);
}

TEST(Fracture, TheSameSceneBreaksTheSameWay) {
  // Same scene, same thread count: the same cuts at the same load steps, the same final state.
  const Broken a = pull_apart(tension_bar(kAlongGrain, 0.0015));
  const Broken b = pull_apart(tension_bar(kAlongGrain, 0.0015));
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_EQ(a.events[k].group, b.events[k].group);
    EXPECT_EQ(a.events[k].time_s, b.events[k].time_s);
  }
  EXPECT_EQ((a.x - b.x).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Fracture, NeedsTheGlobalSolver) {
  wood::Scene scene = tension_bar(kAlongGrain, 0.001);
  scene.pbd->solver = "gauss-seidel";
  scene.pbd->mode = "dynamic";
  try {
    resolve_numerics(scene);
    FAIL() << "no error";
  } catch (const wood::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("tension-bar.json: pbd.fracture: needs pbd.solver"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pbdwood
