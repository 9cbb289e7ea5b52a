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
/// each end: the left grip clamped, the right one loaded by `load` (a load's JSON, named
/// "pull"), run to `end_s` with the numerics `pbd` (the scene's pbd section, fracture on).
/// `fibres` gives the L and R directions.
wood::Scene bar(const std::string& fibres, const std::string& load, const std::string& pbd,
                double end_s, double length = 0.1) {
  return wood::parse_scene(R"({"name": "tension-bar", "geometry": {"type": "box", "size": [)" +
                               std::to_string(length) +
                               R"(, 0.02, 0.02]}, "fibers": {"type": "uniform", )" + fibres +
                               R"(}, "material": {"preset": "sitka-spruce"},
          "supports": [{"name": "grip", "type": "clamp", "box": [[-1, -1, -1], [0.006, 1, 1]]}],
          "loads": [)" + load + R"(], "gravity": [0, 0, 0], "end_time_s": )" +
                               std::to_string(end_s) +
                               R"(, "pbd": {"spacing_m": 0.005, "fracture": true, )" + pbd + "}}",
                           "tension-bar.json");
}

/// The right grip's load: `type` "displacement" [m] or "force" [N] along x, ramped over ramp_s.
std::string pull_load(const std::string& type, double value, double ramp_s, double length = 0.1) {
  return R"({"name": "pull", "type": ")" + type + R"(", "box": [[)" +
         std::to_string(length - 0.006) + R"(, -1, -1], [1, 1, 1]], "value": [)" +
         std::to_string(value) + R"(, 0, 0], "ramp_s": )" + std::to_string(ramp_s) + "}";
}

/// The bar pulled to `pull` [m] over 1 s in static load steps of dt [s].
wood::Scene tension_bar(const std::string& fibres, double pull, double dt, double length = 0.1) {
  return bar(fibres, pull_load("displacement", pull, 1.0, length),
             R"("mode": "static", "dt_s": )" + std::to_string(dt), 1.0, length);
}

/// Dynamic steps of dt [s], one substep each, with the reference preset's damping.
std::string dynamic_steps(double dt) {
  return R"("dt_s": )" + std::to_string(dt) + R"(, "substeps": 1, "damping_per_s": 223.1)";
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
  /// The largest K + U - W over the steps: energy the body has gained beyond the work done on it
  /// [J], and that work then [J].
  double energy_gained = -1e300, work_then = 0;
  double peak_kinetic_after = 0;  ///< the largest kinetic energy after the first cut [J]
  double kinetic_end = 0;         ///< at the end [J]
  double peak_speed_after = 0;    ///< the largest particle speed after the first cut [m/s]
  bool finite = true;             ///< every position finite at every step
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
    fracture.step(solver);
    out.peak_force = std::max(out.peak_force, solver.handle_state(pull).reaction.norm());
    const Energies e = solver.energies();
    if (e.kinetic + e.elastic - e.external_work > out.energy_gained) {
      out.energy_gained = e.kinetic + e.elastic - e.external_work;
      out.work_then = e.external_work;
    }
    out.finite = out.finite && model.particles.x.allFinite();
    if (fracture.events().empty()) continue;
    out.peak_kinetic_after = std::max(out.peak_kinetic_after, e.kinetic);
    out.peak_speed_after =
        std::max(out.peak_speed_after, model.particles.v.colwise().norm().maxCoeff());
  }
  out.events = fracture.events();
  out.fragments = count_fragments(model);
  out.dissipated = fracture.dissipated_energy();
  const Energies e = solver.energies();
  out.energy_balance = e.external_work - e.elastic;
  out.kinetic_end = e.kinetic;
  out.x = model.particles.x;
  out.material = model.material;
  return out;
}

/// The bar pulled along the grain by 0.8 mm in 1000 load steps, run once for the tests that
/// read it.
const Broken& along_grain() {
  static const Broken b = pull_apart(tension_bar(kAlongGrain, 0.0008, 0.001));
  return b;
}

/// The same pull in dynamic steps of 1 ms, run once for the tests that read it.
const Broken& dynamic_pull();

TEST(Fracture, TensionParallelToTheGrainBreaksAcrossItAtTheStrength) {
  // Pulled along L, the bar carries sigma_L = f_t0 over its section at the peak: F = f_t0 A.
  // 15 %: the model's strain is not uniform over the section (the grips' ends concentrate it);
  // measured +5.5 %, the same to 1e-5 with load steps of 1.6, 0.8 and 0.4 um (the staggered
  // steps converge the damage in each).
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
  // error is first order in the load step (measured +2.1 % with steps of 1.6 um, +1.4 % with
  // these 0.8 um, +0.9 % with 0.4 um).
  const Broken& b = along_grain();
  const double expected = b.material.fracture.G_f0 * kArea;
  std::cout << "  W - U = " << b.energy_balance << " J, the law's dissipation " << b.dissipated
            << " J, against G_f0 A = " << expected << " J\n";
  EXPECT_NEAR(b.energy_balance, expected, 0.1 * expected);
}

TEST(Fracture, HalvingTheLoadStepLeavesTheBreakingForce) {
  // Static load steps are staggered: each is solved again with its new damage until the damage
  // converges, so the peak does not lag the load by a step (measured: the same to 1e-5 with
  // steps of 1.6 and 0.8 um; with the explicit update it was 1 % apart, and 6 % on a notched
  // beam). 5 %: the issue's bound for halving the step.
  const Broken coarse = pull_apart(tension_bar(kAlongGrain, 0.0008, 0.002));
  std::cout << "  peak " << coarse.peak_force << " N with 1.6 um steps, "
            << along_grain().peak_force << " N with 0.8 um\n";
  EXPECT_NEAR(coarse.peak_force / along_grain().peak_force, 1.0, 0.05);
  EXPECT_GE(coarse.fragments, 2);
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
  // spacings wide. W - U at the end, split and unloaded, is G_f90 A within 15 % (400 steps of
  // 1 um; measured +7.4 %; the crack band law's own account is G_f90 A to 0.4 %, the rest is
  // elastic energy released in the steps where the last links give). The bar is 50 mm long: in
  // the 100 mm one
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

/// The bar pulled along the grain by 0.8 mm over 1 s in dynamic steps of dt [s].
Broken pulled_dynamically(double dt) {
  return pull_apart(
      bar(kAlongGrain, pull_load("displacement", 0.0008, 1.0), dynamic_steps(dt), 1.0));
}
constexpr double kGripSpeed = 0.0008;  // of the dynamic pulls [m/s]

/// A body that breaks only releases what it stored: it never holds more energy than the work
/// done on it, K + U <= W; and no particle outruns the elastic release of the strength. A
/// stress f released at once sets the material behind the front moving at f / (rho c), c =
/// sqrt(E / rho) (the impedance relation of a longitudinal wave), twice that at a free end,
/// plus the grip's own speed.
void expect_no_blow_up(const Broken& b, double grip_speed) {
  EXPECT_TRUE(b.finite);
  std::cout << "  K + U - W at most " << b.energy_gained << " J (W = " << b.work_then
            << " J); after the first cut the kinetic energy peaks at " << b.peak_kinetic_after
            << " J and the fastest particle at " << b.peak_speed_after << " m/s\n";
  // The step's equilibrium is converged to a relative force residual of 1e-6; the energy terms
  // are then exact to that order of W.
  EXPECT_LE(b.energy_gained, 1e-6 * b.work_then);
  const wood::Material& m = b.material;
  const double release = 2 * m.strength.f_t0 / std::sqrt(m.elastic.E_L * m.density) + grip_speed;
  EXPECT_LE(b.peak_speed_after, release);
}

TEST(Fracture, HalvingTheTimeStepChangesTheBreakingForceByLessThan5Percent) {
  // Dynamic steps of 2 and 1 ms, each far longer than the bar's longitudinal period (2 L / c =
  // 39 us), so the implicit steps are quasi-static; the damage follows the strain one step late,
  // and the peak overshoots the strength by about what one step adds, first order in the step.
  const Broken coarse = pulled_dynamically(0.002);
  const Broken& fine = dynamic_pull();
  std::cout << "  peak " << coarse.peak_force << " N with 2 ms steps, " << fine.peak_force
            << " N with 1 ms; f_t0 A = " << fine.material.strength.f_t0 * kArea << " N\n";
  EXPECT_NEAR(coarse.peak_force / fine.peak_force, 1.0, 0.05);
  for (const Broken* b : {&coarse, &fine}) {
    EXPECT_GE(b->fragments, 2);
    ASSERT_FALSE(b->events.empty());
    EXPECT_EQ(b->events.front().mode, softening_fibre);
  }
}

TEST(Fracture, TheBrokenBarSpringsBackWithoutGainingEnergy) {
  // The clamped fragment, free beyond its grip once the bar breaks, springs back and rings down
  // under the damping; the pulled one moves on with its grip. At the end no more kinetic energy
  // is left than the whole bar moving at the grip's speed.
  const Broken& b = dynamic_pull();
  ASSERT_GE(b.fragments, 2);
  expect_no_blow_up(b, kGripSpeed);
  const double mass = b.material.density * 0.1 * kArea;
  std::cout << "  kinetic energy at the end " << b.kinetic_end << " J\n";
  EXPECT_LE(b.kinetic_end, 0.5 * mass * kGripSpeed * kGripSpeed);
}

TEST(Fracture, ALoadHeldAt80PercentOfTheFailureLoadBreaksNothingIn5s) {
  // A force of 0.8 times the bar's own failure load (the static pull's peak), ramped over 0.5 s
  // and held to 5 s: in dynamic steps of 5 ms, and with the interactive preset (60 Hz steps,
  // tolerance 1e-3). Nothing softens, nothing is cut.
  const double load = 0.8 * along_grain().peak_force;
  for (const std::string& pbd : {dynamic_steps(0.005), std::string(R"("preset": "interactive")")}) {
    SCOPED_TRACE(pbd);
    const Broken b = pull_apart(bar(kAlongGrain, pull_load("force", load, 0.5), pbd, 5.0));
    EXPECT_TRUE(b.finite);
    EXPECT_TRUE(b.events.empty());
    EXPECT_EQ(b.dissipated, 0.0);
    EXPECT_EQ(b.fragments, 1);
  }
}

TEST(Fracture, TheInteractivePresetBreaksTheBarWithoutBlowingUp) {
  // 60 Hz steps (docs/solver.md, "Numerics presets"): the 0.8 mm pull over 1 s is 60 steps, and
  // the bar breaks within a few of them.
  const Broken b = pull_apart(
      bar(kAlongGrain, pull_load("displacement", 0.0008, 1.0), R"("preset": "interactive")", 1.0));
  std::cout << "  peak " << b.peak_force
            << " N against f_t0 A = " << b.material.strength.f_t0 * kArea << " N; "
            << b.events.size() << " groups cut\n";
  EXPECT_GE(b.fragments, 2);
  ASSERT_FALSE(b.events.empty());
  for (const FractureEvent& e : b.events) EXPECT_EQ(e.mode, softening_fibre);
  expect_no_blow_up(b, kGripSpeed);
}

const Broken& dynamic_pull() {
  static const Broken b = pulled_dynamically(0.001);
  return b;
}

TEST(Fracture, ABentBeamCracksFirstOnItsTensionFaceAtMidspan) {
  // Three-point bending of a clear spruce beam 500 x 50 x 50 mm at 1 cm spacing (grain along the
  // span), on rollers 490 mm apart, pushed down at midspan by 8 mm in static load steps. The
  // bending stress is largest on the bottom face under the load: the first crack is there, in
  // fibre tension, with its normal along the span, and the crack grows up through the depth.
  const wood::Scene scene = test::spruce_three_point(
      R"([{"name": "pull", "type": "displacement", "box": [[0.24, -1, 0.044], [0.26, 1, 1]],
           "value": [0, 0, -0.008], "components": [false, false, true], "ramp_s": 1.0}])",
      R"("gravity": [0, 0, 0], "end_time_s": 1.0,
         "pbd": {"spacing_m": 0.01, "mode": "static", "dt_s": 0.005, "fracture": true})");
  const Broken b = pull_apart(scene);
  ASSERT_FALSE(b.events.empty());
  const FractureEvent& first = b.events.front();
  const double h = 0.01;
  std::cout << "  peak " << b.peak_force << " N; first cut at x = " << first.point.x()
            << " m, z = " << first.point.z() << " m; " << b.events.size() << " groups cut\n";
  EXPECT_EQ(first.mode, softening_fibre);
  EXPECT_NEAR(std::abs(first.normal.x()), 1.0, 1e-12);
  EXPECT_LT(first.point.z(), h);                   // the bottom layer
  EXPECT_LE(std::abs(first.point.x() - 0.25), h);  // under the load
  double highest = 0;
  for (const FractureEvent& e : b.events)
    if (e.mode == softening_fibre) highest = std::max(highest, e.point.z());
  EXPECT_GT(highest, h);  // grown up from the face, cut through its second layer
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
