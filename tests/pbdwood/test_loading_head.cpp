// A displacement load that prescribes only z (`"components": [false, false, true]`): a loading
// head that compresses a spruce prism and lets it slide laterally, as in ASTM D143's compression
// tests. The prism stands on a base that is a roller in z, with the minimum against rigid motion
// (a roller in x on one particle and one in y on the line of particles through it along x).
// Grain along the prism (L = z), the static global solve: the head carries no lateral force and
// the vertical stiffness is E_L A over the particle layers' distance. Grain at 30 degrees in
// the x-z plane: the prism shears under the head, which slides with it; with every component
// prescribed the head holds it and carries a lateral force. Both solvers and both modes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/solver.hpp"

namespace pbdwood {
namespace {

constexpr double kWidth = 0.03, kLength = 0.08;  // [m], 3 x 3 x 8 particles at 1 cm
constexpr double kU = 8e-5;                      // head displacement along -z [m] (strain 1e-3)
constexpr int kHead = 3;                         // handle index: base, pin_x, guide_y, head

/// The prism with grain L = (sin t, 0, cos t), R = y, the head's components and pbd section.
/// The head and the base hold one particle layer each (regions one spacing thick), the rigid-body
/// rollers the particle at the origin's corner and the line through it along x.
wood::Scene prism(double grain_deg, const std::string& components, const std::string& pbd,
                  double end_time = 1, double spacing = 0.01) {
  const double t = grain_deg * M_PI / 180, h = spacing;
  std::ostringstream s;
  s.precision(17);
  s << R"({"name": "prism", "geometry": {"type": "box", "size": [)" << kWidth << ", " << kWidth
    << ", " << kLength << R"(]},
      "fibers": {"type": "uniform", "L": [)"
    << std::sin(t) << ", 0, " << std::cos(t) << R"(], "R": [0, 1, 0]},
      "material": {"preset": "sitka-spruce"},
      "supports": [
        {"name": "base", "type": "roller", "box": [[-1, -1, -1], [1, 1, )"
    << h << R"(]], "normal": [0, 0, 1]},
        {"name": "pin_x", "type": "roller", "box": [[-1, -1, -1], [)"
    << h << ", " << h << ", " << h << R"(]], "normal": [1, 0, 0]},
        {"name": "guide_y", "type": "roller", "box": [[-1, -1, -1], [1, )"
    << h << ", " << h << R"(]], "normal": [0, 1, 0]}],
      "loads": [{"name": "head", "type": "displacement", "box": [[-1, -1, )"
    << kLength - h << R"(], [1, 1, 1]],
                 "value": [0, 0, )"
    << -kU << R"(], "components": )" << components << R"(, "ramp_s": 0.005}],
      "end_time_s": )"
    << end_time << R"(, "pbd": )" << pbd << "}";
  return wood::parse_scene(s.str(), "prism.json");
}

std::string static_at(double spacing) {
  std::ostringstream o;
  o << R"({"mode": "static", "dt_s": 1, "spacing_m": )" << spacing << "}";
  return o.str();
}

const std::string kOnlyZ = "[false, false, true]", kAll = "[true, true, true]";
const std::string kStatic = static_at(0.01);

struct Outcome {
  HandleState head;
  Eigen::Vector3d support_reaction = Eigen::Vector3d::Zero();  ///< summed over the supports
  /// The elastic force the body's constraints exert on the head's particles, summed (the force
  /// the head must supply to hold them) [N]: from the global solver's gradient, or from the last
  /// Gauss-Seidel substep's multipliers.
  Eigen::Vector3d elastic_on_head = Eigen::Vector3d::Zero();
  double head_z = 0, base_z = 0;  ///< mean rest height of the head's and the base's particles
  bool head_kinematic = false;
  bool at_rest = false;
  long unconverged_steps = 0;
};

Outcome run(const wood::Scene& s) {
  const Numerics n = resolve_numerics(s);
  Model m = build_lattice_model(s, n);
  Solver solver(m, n);
  while (solver.time() < s.end_time_s - 0.5 * n.dt_s) solver.step();
  Outcome r;
  r.head = solver.handle_state(kHead);
  for (int k = 0; k < kHead; ++k) r.support_reaction += solver.handle_state(k).reaction;
  const Handle& head = m.handles[kHead];
  if (const GlobalSolver* g = solver.global_solver()) {
    r.elastic_on_head = g->elastic_force_on_handle(kHead);
  } else {
    r.elastic_on_head = -constraint_force_sum(m, n.substep_s(), handle_constraints(m, head));
  }
  for (int i : head.particles) r.head_z += m.particles.rest_x(2, i) / double(head.particles.size());
  const Handle& base = m.handles[0];
  for (int i : base.particles) r.base_z += m.particles.rest_x(2, i) / double(base.particles.size());
  r.head_kinematic = m.particles.inv_mass[head.particles[0]] == 0;
  r.at_rest = solver.at_rest();
  r.unconverged_steps = solver.convergence().unconverged_steps;
  return r;
}

TEST(LoadingHead, AlongTheGrainTheHeadCarriesNoLateralForceAndTheStiffnessIsELA) {
  const wood::Material mat = wood::material_preset("sitka-spruce");
  const double A = kWidth * kWidth;
  // The FE's stiffness of the same scene is E_L A / L (fem_reference's LoadingHead test, to
  // round-off): its head and base hold the end faces, a length L apart.
  const double fe_stiffness = mat.elastic.E_L * A / kLength;
  std::vector<double> excess, ratio;
  for (const double spacing : {0.01, 0.005, 0.0025}) {
    const Outcome r = run(prism(0, kOnlyZ, static_at(spacing), 1, spacing));
    EXPECT_EQ(r.unconverged_steps, 0);
    // The head's particles are dynamic: only z is prescribed, and exactly.
    EXPECT_FALSE(r.head_kinematic);
    EXPECT_NEAR(r.head.displacement.z(), -kU, 1e-15);
    const double Rz = r.head.reaction.z();
    ASSERT_LT(Rz, 0);  // the head pushes down
    // The reported reaction has the prescribed component alone.
    EXPECT_EQ(r.head.reaction.x(), 0.0);
    EXPECT_EQ(r.head.reaction.y(), 0.0);
    // Free components are in equilibrium: the body's constraints pull the head's particles
    // sideways by no more than the solve's residual (tolerance 1e-6 of the force scale, which
    // is of the order of |R_z|), while vertically they carry the whole reaction.
    EXPECT_LT(r.elastic_on_head.head<2>().norm(), 1e-5 * std::abs(Rz));
    EXPECT_NEAR(r.elastic_on_head.z(), Rz, 1e-5 * std::abs(Rz));
    // The supports carry the load, laterally nothing.
    EXPECT_NEAR(r.support_reaction.z(), -Rz, 1e-5 * std::abs(Rz));
    EXPECT_LT(r.support_reaction.head<2>().norm(), 1e-5 * std::abs(Rz));
    // The strain is u over the distance of the held particle layers, L - spacing.
    const double gauge = r.head_z - r.base_z;
    const double modulus = (-Rz / A) / (kU / gauge);
    excess.push_back(modulus / mat.elastic.E_L - 1);
    ratio.push_back((-Rz / kU) / fe_stiffness);
    std::printf(
        "[ figure ] loading head, grain along z, static, spacing %.4f m: R_z = %.6e N, "
        "modulus over the layers' distance = %.5f E_L, stiffness / FE's E_L A / L = %.5f\n",
        spacing, Rz, modulus / mat.elastic.E_L, ratio.back());
  }
  // Along the grain the lattice carries E_L (rods E_L - k_L, shape matching k_L; docs/solver.md,
  // "Stiffness mapping") in the interior; the groups cut by the prism's sides weigh their axial
  // members more (their second moment along z exceeds the mean over the axes), which stiffens a
  // fraction ~ spacing / width of them, and the held layers are L - spacing apart. So the
  // stiffness converges to the FE's at first order: each halving of the spacing must cut the
  // excess of the modulus and of the stiffness ratio by at least a third (measured: halved,
  // 0.45 and 0.47), and the first-order Richardson extrapolation of the two finest,
  // 2 r(h / 2) - r(h), must be the FE's stiffness to 1 %, the size of the O(h^2) remainder
  // (measured 0.9945).
  for (std::size_t k = 1; k < excess.size(); ++k) {
    EXPECT_GT(excess[k], 0.0);
    EXPECT_LT(excess[k], excess[k - 1] * (2.0 / 3.0));
    EXPECT_LT(ratio[k] - 1, (ratio[k - 1] - 1) * (2.0 / 3.0));
  }
  const double extrapolated = 2 * ratio[2] - ratio[1];
  std::printf("[ figure ] loading head, grain along z: extrapolated stiffness / FE's = %.5f\n",
              extrapolated);
  EXPECT_NEAR(extrapolated, 1.0, 0.01);
}

// The state an off-axis grain takes under uniaxial stress has shear: gamma_xz / eps_zz is
// S'_35 / S'_33 of the compliance rotated by 30 degrees, about 1.5 for spruce, so a free head
// slides sideways by about as much as it moves down, and a head that holds x pushes sideways.
TEST(LoadingHead, OffAxisGrainShearsAndTheHeadSlidesWithIt) {
  const Outcome free = run(prism(30, kOnlyZ, kStatic));
  const Outcome held = run(prism(30, kAll, kStatic));
  EXPECT_EQ(free.unconverged_steps + held.unconverged_steps, 0);
  const double Rz = free.head.reaction.z(), Rz_held = held.head.reaction.z();
  std::printf(
      "[ figure ] loading head, grain at 30 deg, static: only z prescribed R = (%.4e, %.4e, "
      "%.4e) N, head u_x / u_z = %.4f; all prescribed R = (%.4e, %.4e, %.4e) N, R_z ratio "
      "%.4f\n",
      free.head.reaction.x(), free.head.reaction.y(), Rz, free.head.displacement.x() / -kU,
      held.head.reaction.x(), held.head.reaction.y(), Rz_held, Rz_held / Rz);
  EXPECT_FALSE(free.head_kinematic);
  EXPECT_TRUE(held.head_kinematic);
  // Free: no lateral reaction, the body in lateral equilibrium at the head, and the head's
  // particles slide sideways (more than a tenth of the vertical motion; measured 1.25, where the
  // continuum's 2 eps_xz / eps_zz is 1.57 (fem_reference's LoadingHead test): at three particles
  // across, the lattice's boundary groups and its mapping, which leaves E_T and Poisson coupling
  // to calibration, make it slide less).
  EXPECT_EQ(free.head.reaction.x(), 0.0);
  EXPECT_EQ(free.head.reaction.y(), 0.0);
  EXPECT_LT(free.elastic_on_head.head<2>().norm(), 1e-5 * std::abs(Rz));
  EXPECT_GT(std::abs(free.head.displacement.x()), 0.1 * kU);
  EXPECT_LT(free.support_reaction.head<2>().norm(), 1e-5 * std::abs(Rz));
  // Held: the head does not move sideways and carries a lateral force of the order of the
  // vertical one (more than a tenth of it), and the prism is stiffer.
  EXPECT_EQ(held.head.displacement.x(), 0.0);
  // Measured |R_x| / |R_z| = 0.12 and an R_z ratio of 1.21.
  EXPECT_GT(std::abs(held.head.reaction.x()), 0.05 * std::abs(Rz_held));
  EXPECT_GT(Rz_held / Rz, 1.1);
}

// The same free head in time: the global solver's interactive preset and Gauss-Seidel's
// reference preset, the load ramped over 5 ms and settled until 30 ms, against the static
// answer.
TEST(LoadingHead, BothSolversInTimeSettleOnTheStaticSlide) {
  const Outcome statics = run(prism(30, kOnlyZ, kStatic));
  const Outcome global = run(prism(30, kOnlyZ, R"({"preset": "interactive"})", 0.3));
  const Outcome gs =
      run(prism(30, kOnlyZ, R"({"solver": "gauss-seidel", "preset": "reference"})", 0.03));
  const double Rz = statics.head.reaction.z(), ux = statics.head.displacement.x();
  const std::pair<const char*, const Outcome*> runs[] = {{"global interactive", &global},
                                                         {"gauss-seidel reference", &gs}};
  for (const auto& [name, outcome] : runs) {
    const Outcome& r = *outcome;
    std::printf(
        "[ figure ] loading head, grain at 30 deg, %s: R_z / static = %.5f, u_x / static = "
        "%.5f, lateral force on the head %.2e N, supports' lateral reaction %.2e N, at rest "
        "%d\n",
        name, r.head.reaction.z() / Rz, r.head.displacement.x() / ux,
        r.elastic_on_head.head<2>().norm(), r.support_reaction.head<2>().norm(), r.at_rest);
    EXPECT_FALSE(r.head_kinematic) << name;
    EXPECT_NEAR(r.head.displacement.z(), -kU, 1e-12) << name;
    EXPECT_EQ(r.head.reaction.x(), 0.0) << name;
    EXPECT_EQ(r.head.reaction.y(), 0.0) << name;
  }
  // The interactive preset's accuracy (docs/verification.md): within 5 % of the static answer
  // (measured 1e-5 and 6e-5), and at rest the free head in lateral equilibrium and the supports
  // without lateral load to its tolerance, 1e-3 of the force scale (measured 5e-10).
  EXPECT_TRUE(global.at_rest);
  EXPECT_NEAR(global.head.reaction.z(), Rz, 0.05 * std::abs(Rz));
  EXPECT_NEAR(global.head.displacement.x(), ux, 0.05 * std::abs(ux));
  EXPECT_LT(global.elastic_on_head.head<2>().norm(), 1e-3 * std::abs(Rz));
  EXPECT_LT(global.support_reaction.head<2>().norm(), 1e-3 * std::abs(Rz));
  // Gauss-Seidel's reference preset: within 15 % of the static answer, its documented accuracy
  // against Timoshenko on the cantilever and the three-point bend (measured -6.1 % in R_z and
  // -9.2 % in the slide, two sweeps per substep). At rest nothing pushes the body sideways: the
  // head's free axes carry nothing, so the supports' lateral reactions vanish (measured 1.3e-8
  // of R_z). The per-particle forces of the multipliers are no check here: an unconverged
  // Gauss-Seidel iterate is not in equilibrium particle by particle (they put 0.19 R_z sideways
  // on the head's particles while these are at rest).
  EXPECT_TRUE(gs.at_rest);
  EXPECT_NEAR(gs.head.reaction.z(), Rz, 0.15 * std::abs(Rz));
  EXPECT_NEAR(gs.head.displacement.x(), ux, 0.15 * std::abs(ux));
  EXPECT_LT(gs.support_reaction.head<2>().norm(), 1e-6 * std::abs(Rz));
}

}  // namespace
}  // namespace pbdwood
