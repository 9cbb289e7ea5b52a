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

/// A spruce bar `length` x 20 x 20 mm at 5 mm spacing, along x, gripped over its last 6 mm at
/// each end: the left grip clamped, the right one pulled along x to `pull` [m] over 1 s in
/// static load steps of dt [s]. `fibres` gives the L and R directions.
wood::Scene tension_bar(const std::string& fibres, double pull, double dt, double length = 0.1) {
  const std::string grip = std::to_string(length - 0.006);
  return wood::parse_scene(R"({"name": "tension-bar", "geometry": {"type": "box", "size": [)" +
                               std::to_string(length) + R"(, 0.02, 0.02]},
          "fibers": {"type": "uniform", )" +
                               fibres + R"(}, "material": {"preset": "sitka-spruce"},
          "supports": [{"name": "grip", "type": "clamp", "box": [[-1, -1, -1], [0.006, 1, 1]]}],
          "loads": [{"name": "pull", "type": "displacement", "box": [[)" +
                               grip + R"(, -1, -1], [1, 1, 1]],
                     "value": [)" +
                               std::to_string(pull) + R"(, 0, 0], "ramp_s": 1.0}],
          "gravity": [0, 0, 0], "end_time_s": 1.0,
          "pbd": {"spacing_m": 0.005, "mode": "static", "dt_s": )" +
                               std::to_string(dt) + R"(, "fracture": true}})",
                           "tension-bar.json");
}

const char* kAlongGrain = R"("L": [1, 0, 0], "R": [0, 1, 0])";
const char* kAcrossGrain = R"("L": [0, 1, 0], "R": [1, 0, 0])";
constexpr double kArea = 0.02 * 0.02;  // the bar's section [m^2]

struct Broken {
  double peak_force = 0;  ///< the largest reaction of the pulled grip [N]
  std::vector<FractureEvent> events;
  int fragments = 0;
  double dissipated = 0;      ///< Fracture::dissipated_energy [J]
  double energy_balance = 0;  ///< external work less elastic energy at the end [J]
  Eigen::Matrix3Xd x;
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
  out.dissipated = fracture.dissipated_energy();
  const Energies e = solver.energies();
  out.energy_balance = e.external_work - e.elastic;
  out.x = model.particles.x;
  out.material = model.material;
  return out;
}

/// The bar pulled along the grain in 0.8 mm over 800 load steps, run once for the tests that
/// read it.
const Broken& along_grain() {
  static const Broken b = pull_apart(tension_bar(kAlongGrain, 0.0008, 0.001));
  return b;
}

TEST(Fracture, TensionParallelToTheGrainBreaksAcrossItAtTheStrength) {
  // Pulled along L, the bar carries sigma_L = f_t0 over its section at the peak: F = f_t0 A.
  // 15 %: the model's strain is not uniform over the section (the grips' ends concentrate it),
  // and the damage lags the strain by one load step.
  const Broken& b = along_grain();
  const double expected = b.material.strength.f_t0 * kArea;
  std::cout << "  peak " << b.peak_force << " N against f_t0 A = " << expected << " N; "
            << b.events.size() << " groups cut, " << b.fragments << " fragments\n";
  EXPECT_NEAR(b.peak_force, expected, 0.15 * expected);
  ASSERT_FALSE(b.events.empty());
  EXPECT_EQ(b.events.front().mode, softening_fibre);
  for (const FractureEvent& e : b.events) {
    EXPECT_EQ(e.mode, softening_fibre);
    EXPECT_NEAR(std::abs(e.normal.x()), 1.0, 1e-12);  // the crack runs across the grain
  }
  EXPECT_GE(b.fragments, 2);
}

TEST(Fracture, ABarBrokenAcrossTheGrainHasDissipatedItsFractureEnergy) {
  // In static load steps the work done on the bar that is not stored has been dissipated: at
  // the end, broken through and unloaded, W - U is the energy of the crack, G_f0 A. 10 %: the
  // damage lags the strain by one load step (measured +6 % with steps of 1.5 um, +3.5 % with
  // these 1 um, +3.3 % with 0.75 um), and the last steps release what is left at once.
  const Broken& b = along_grain();
  const double expected = b.material.fracture.G_f0 * kArea;
  std::cout << "  W - U = " << b.energy_balance << " J, the law's dissipation " << b.dissipated
            << " J, against G_f0 A = " << expected << " J\n";
  EXPECT_NEAR(b.energy_balance, expected, 0.1 * expected);
}

TEST(Fracture, TensionAcrossTheGrainSplitsAlongItAtTheRatioOfTheStrengths) {
  // Pulled along R, the bar splits along the grain (crack normal R) at f_t90 A; against the
  // parallel bar, in the ratio f_t90 / f_t0 within 30 %.
  const Broken across = pull_apart(tension_bar(kAcrossGrain, 0.0008, 0.002));
  const double expected = across.material.strength.f_t90 * kArea;
  std::cout << "  peak " << across.peak_force << " N against f_t90 A = " << expected << " N; "
            << across.events.size() << " groups cut, " << across.fragments << " fragments; W - U "
            << across.energy_balance
            << " J against G_f90 A = " << across.material.fracture.G_f90 * kArea << " J\n";
  ASSERT_FALSE(across.events.empty());
  for (const FractureEvent& e : across.events) {
    EXPECT_EQ(e.mode, softening_matrix);
    EXPECT_NEAR(std::abs(e.normal.x()), 1.0, 1e-12);  // R is along x: the split runs along L
  }
  EXPECT_GE(across.fragments, 2);
  const double ratio = across.peak_force / along_grain().peak_force;
  const double strengths = across.material.strength.f_t90 / across.material.strength.f_t0;
  EXPECT_NEAR(ratio / strengths, 1.0, 0.3);
}

TEST(Fracture, ABarSplitAlongTheGrainHasDissipatedItsFractureEnergy) {
  // Across the grain the crack opens the shape-matching links of two layers of groups: a band two
  // spacings wide. W - U at the end, split and unloaded, is G_f90 A within 15 %: the damage's
  // one-step lag (400 steps of 1 um; measured +11 %). The bar is 50 mm long: in the 100 mm one
  // the elastic energy the bar stores at the peak exceeds what the band's softening can take
  // (snap-back: length / E_R > band width (r_f - 1) / E_R), so the split comes as a sudden drop
  // and releases that energy at once.
  const Broken b = pull_apart(tension_bar(kAcrossGrain, 0.0004, 0.0025, 0.05));
  const double expected = b.material.fracture.G_f90 * kArea;
  std::cout << "  W - U = " << b.energy_balance << " J, the law's dissipation " << b.dissipated
            << " J, against G_f90 A = " << expected << " J; " << b.fragments << " fragments\n";
  EXPECT_GE(b.fragments, 2);
  EXPECT_NEAR(b.energy_balance, expected, 0.15 * expected);
}

TEST(Fracture, TheSameSceneBreaksTheSameWay) {
  // Same scene, same thread count: the same cuts at the same load steps, the same final state.
  const Broken a = pull_apart(tension_bar(kAlongGrain, 0.0015, 0.005));
  const Broken b = pull_apart(tension_bar(kAlongGrain, 0.0015, 0.005));
  ASSERT_FALSE(a.events.empty());
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_EQ(a.events[k].group, b.events[k].group);
    EXPECT_EQ(a.events[k].time_s, b.events[k].time_s);
  }
  EXPECT_EQ((a.x - b.x).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Fracture, NeedsTheGlobalSolver) {
  wood::Scene scene = tension_bar(kAlongGrain, 0.001, 0.005);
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
