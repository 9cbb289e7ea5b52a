// The global solver (global/global_solver.hpp) on the example cantilever and the three-point bend:
// the static mode against Timoshenko and statics, the presets against the static answer (the
// converged one), the energy at rest against the work of the load, stability under a sudden
// load, and Newton and Krylov iteration counts that do not grow with the resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "cantilever_fixture.hpp"
#include "pbdwood/model/quaternion.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/solver.hpp"
#include "scene_fixtures.hpp"
#include "wood/beam_theory.hpp"

namespace pbdwood {
namespace {

using test::Beam;

struct Outcome {
  double deflection = 0;  ///< mean displacement of the load region along -z [m]
  Eigen::Vector3d support_reaction = Eigen::Vector3d::Zero();  ///< summed over the supports [N]
  double elastic = 0;                                          ///< elastic energy at the end [J]
  double load_work = 0;  ///< f . u of the loads at the end [J]
  double external_work = 0;
  bool at_rest = false;
  ConvergenceLog convergence;
};

/// Runs a scene to its end time; the load is handle `load` (force), the rest are supports.
Outcome run(const wood::Scene& s, int load) {
  const Numerics n = resolve_numerics(s);
  Model m = build_lattice_model(s, n);
  Solver solver(m, n);
  while (solver.time() < s.end_time_s - 0.5 * n.dt_s) solver.step();
  Outcome r;
  r.deflection = -solver.handle_state(load).displacement.z();
  for (std::size_t k = 0; k < m.handles.size(); ++k)
    if (m.handles[k].support())
      r.support_reaction += solver.handle_state(static_cast<int>(k)).reaction;
  // The load is spread evenly over its particles: f . u = F . (mean u).
  r.load_work = solver.handle_state(load).reaction.dot(solver.handle_state(load).displacement);
  const Energies e = solver.energies();
  r.elastic = e.elastic;
  r.external_work = e.external_work;
  r.at_rest = solver.at_rest();
  r.convergence = solver.convergence();
  return r;
}

std::string pbd(const std::string& preset_or_mode, double spacing = 0.01) {
  std::ostringstream o;
  if (preset_or_mode == "static")
    o << R"({"mode": "static", "dt_s": 1, "spacing_m": )" << spacing << "}";
  else
    o << R"({"preset": ")" << preset_or_mode << R"(", "spacing_m": )" << spacing << "}";
  return o.str();
}

void report(const char* what, const Outcome& r, double reference) {
  long newton = 0, krylov = 0;
  for (int k : r.convergence.newton_iterations) newton += k;
  for (int k : r.convergence.krylov_iterations) krylov += k;
  std::printf(
      "[ figure ] %s: deflection=%.6e ratio=%.5f steps=%ld newton/step=%.2f krylov/newton=%.1f "
      "worst residual=%.2e\n",
      what, r.deflection, r.deflection / reference, r.convergence.steps,
      static_cast<double>(newton) / std::max(1L, r.convergence.steps),
      newton ? static_cast<double>(krylov) / newton : 0.0, r.convergence.worst_residual);
}

/// The static answer of the example beam, shared by the tests that compare against it.
const Outcome& cantilever_static() {
  static const Outcome r = run(test::scene(Beam{}, pbd("static"), 1), 1);
  return r;
}

TEST(Cantilever, StaticModeMatchesTimoshenkoAndStatics) {
  const Beam b;
  const Outcome& r = cantilever_static();
  report("cantilever static", r, test::timoshenko(b));
  EXPECT_EQ(r.convergence.unconverged_steps, 0);
  // The accuracy required of converged answers: within 3 % of Timoshenko (measured 2.7 %
  // stiffer, the discretisation error of 5 particles through the depth; the spacing study of
  // test_cantilever.cpp shows it converging).
  EXPECT_NEAR(r.deflection, test::timoshenko(b), 0.03 * test::timoshenko(b));
  // Equilibrium to the solver's tolerance (1e-6 of the force scale): the clamp carries the load.
  EXPECT_NEAR(r.support_reaction.z(), b.force, 1e-5 * b.force);
  EXPECT_NEAR(r.support_reaction.x(), 0, 1e-5 * b.force);
  // Clapeyron: a linear body at rest under a dead load stores half the load's work, F u / 2.
  // Geometric nonlinearity at this deflection (1e-3 rad at the tip) is far below the 2 % allowed;
  // the trapezoid rule over the single load step gives the work exactly.
  EXPECT_NEAR(r.elastic, 0.5 * r.load_work, 0.02 * 0.5 * r.load_work);
  EXPECT_NEAR(r.external_work, 0.5 * r.load_work, 0.02 * 0.5 * r.load_work);
}

TEST(Cantilever, InteractivePresetIsWithinFivePercentOfTheStaticAnswer) {
  const Beam b;
  const Outcome r = run(test::scene(b, pbd("interactive"), 0.5), 1);
  report("cantilever interactive", r, cantilever_static().deflection);
  EXPECT_TRUE(r.at_rest);
  EXPECT_EQ(r.convergence.unconverged_steps, 0);
  EXPECT_NEAR(r.deflection, cantilever_static().deflection, 0.05 * cantilever_static().deflection);
  // At rest the state is converged, not merely quiet: the elastic energy is half the load's work
  // (an unconverged Gauss-Seidel state holds many times the energy put in).
  EXPECT_NEAR(r.elastic, 0.5 * r.load_work, 0.02 * 0.5 * r.load_work);
}

TEST(Cantilever, InteractivePresetIsStableUnderASuddenFullLoad) {
  Beam b;
  b.ramp = 0;  // the whole load in the first step
  const Outcome r = run(test::scene(b, pbd("interactive"), 0.5), 1);
  report("cantilever interactive, sudden load", r, cantilever_static().deflection);
  EXPECT_TRUE(r.at_rest);
  EXPECT_NEAR(r.deflection, cantilever_static().deflection, 0.05 * cantilever_static().deflection);
}

TEST(Cantilever, ReferencePresetSettlesOnTheStaticAnswer) {
  // 0.1 ms implicit steps through the 0.02 s ramp and 0.06 s of settling (zeta ~ 0.1 on the
  // first bending mode): the dynamic answer at rest and the static one solve the same
  // equilibrium, so they agree to the settling and the tolerance, well inside 0.5 %.
  const Beam b;
  const Outcome r = run(test::scene(b, pbd("reference"), 0.08), 1);
  report("cantilever reference", r, cantilever_static().deflection);
  EXPECT_TRUE(r.at_rest);
  EXPECT_EQ(r.convergence.unconverged_steps, 0);
  EXPECT_NEAR(r.deflection, cantilever_static().deflection, 0.005 * cantilever_static().deflection);
  EXPECT_NEAR(r.deflection, test::timoshenko(b), 0.03 * test::timoshenko(b));
}

TEST(Cantilever, InteractivePresetHoldsOnALongerBeamAndAFlatwisePlank) {
  // The interactive preset's error must not depend on the load case: a beam twice as long, and a
  // plank 0.1 m wide and 0.02 m thick bent about its weak axis.
  Beam longer;
  longer.length = 1.0;
  Beam plank;
  plank.width = 0.1;
  plank.depth = 0.02;
  plank.force = 10;
  for (const Beam& b : {longer, plank}) {
    const Outcome statics = run(test::scene(b, pbd("static"), 1), 1);
    const Outcome inter = run(test::scene(b, pbd("interactive"), 1.0), 1);
    report("interactive vs static", inter, statics.deflection);
    EXPECT_EQ(statics.convergence.unconverged_steps, 0);
    EXPECT_NEAR(inter.deflection, statics.deflection, 0.05 * statics.deflection)
        << "L " << b.length << " width " << b.width << " depth " << b.depth;
    EXPECT_NEAR(statics.deflection, test::timoshenko(b), 0.05 * test::timoshenko(b));
  }
}

/// scenes/spruce-3pb.json's three-point bend with the given pbd section.
wood::Scene three_point(const std::string& pbd_section, double end_time) {
  std::ostringstream members;
  members << R"("end_time_s": )" << end_time << R"(, "pbd": )" << pbd_section;
  return test::spruce_three_point(R"([{"name": "mid", "type": "force",
      "box": [[0.24, -1, 0.04], [0.26, 1, 1]], "value": [0, 0, -100], "ramp_s": 0.01}])",
                                  members.str());
}

TEST(ThreePointBending, StaticAndInteractiveAgreeWithTimoshenkoAndStatics) {
  const Outcome statics = run(three_point(pbd("static"), 1), 5);
  const Outcome inter = run(three_point(pbd("interactive"), 0.5), 5);
  const wood::Material mat = wood::material_preset("sitka-spruce");
  const double theory = wood::timoshenko_three_point_deflection(100, 0.49, 0.02, mat.elastic.E_L,
                                                                mat.elastic.G_LT, {0.05, 0.05});
  report("three-point static", statics, theory);
  report("three-point interactive", inter, statics.deflection);
  // Where the Gauss-Seidel interactive preset was 56 times too soft: within 5 % of converged.
  EXPECT_NEAR(inter.deflection, statics.deflection, 0.05 * statics.deflection);
  // Converged answer within 5 % of beam theory (measured 3.8 % stiffer: the supports hold one
  // particle line each, and the lattice's discretisation error, as for the Gauss-Seidel solver).
  EXPECT_NEAR(statics.deflection, theory, 0.05 * theory);
  // The rollers carry the load; the horizontal rollers nothing (no horizontal load).
  EXPECT_NEAR(statics.support_reaction.z(), 100, 1e-5 * 100);
  EXPECT_NEAR(statics.support_reaction.x(), 0, 1e-5 * 100);
  EXPECT_NEAR(statics.elastic, 0.5 * statics.load_work, 0.02 * 0.5 * statics.load_work);
}

TEST(Cantilever, NewtonAndKrylovIterationsDoNotGrowWithResolution) {
  // The coarse space of rigid blocks carries the low modes at every spacing, so the iterations
  // per Newton step stay bounded as the lattice is refined (required: within a factor of 2 between
  // 2, 1 and 0.5 cm; the last is 10 k particles).
  const Beam b;
  double lo = 1e300, hi = 0;
  int newton_lo = 1 << 30, newton_hi = 0;
  for (double h : {0.02, 0.01, 0.005}) {
    const Outcome r = run(test::scene(b, pbd("static", h), 1), 1);
    long newton = 0, krylov = 0;
    for (int k : r.convergence.newton_iterations) newton += k;
    for (int k : r.convergence.krylov_iterations) krylov += k;
    const double per = static_cast<double>(krylov) / std::max(1L, newton);
    std::printf(
        "[ figure ] static cantilever spacing %.3f m: newton %ld, krylov per newton %.1f, "
        "deflection / Timoshenko %.4f\n",
        h, newton, per, r.deflection / test::timoshenko(b));
    EXPECT_EQ(r.convergence.unconverged_steps, 0);
    lo = std::min(lo, per), hi = std::max(hi, per);
    newton_lo = std::min<int>(newton_lo, newton), newton_hi = std::max<int>(newton_hi, newton);
  }
  EXPECT_LT(hi, 2 * lo);
  EXPECT_LE(newton_hi, 2 * newton_lo);
}

}  // namespace
}  // namespace pbdwood

namespace pbdwood {
namespace {

TEST(GlobalSolver, PreconditionersReachTheSameAnswerInFewerIterationsWithCoarseSpaceAndLines) {
  // The static example beam solved with each preconditioner: the answer is the Newton solution
  // whatever preconditions CG (to the tolerance, 1e-6 of the force scale), and the iterations
  // show what each level of the design contributes: a coarse space of rigid blocks for the low
  // modes, a line smoother along the rods for the stiff fibre direction.
  const wood::Scene s = test::scene(Beam{}, pbd("static"), 1);
  const Numerics n = resolve_numerics(s);
  struct Variant {
    const char* name;
    Preconditioner::Kind kind;
    bool affine;
  };
  const Variant variants[] = {{"block Jacobi", Preconditioner::Kind::block_jacobi, false},
                              {"two-level, rigid blocks", Preconditioner::Kind::two_level, false},
                              {"two-level, affine blocks", Preconditioner::Kind::two_level, true},
                              {"rod lines + rigid blocks", Preconditioner::Kind::rod_lines, false}};
  std::vector<double> tip, krylov;
  for (const Variant& v : variants) {
    Model m = build_lattice_model(s, n);
    GlobalSettings settings;
    settings.preconditioner = v.kind;
    settings.affine_blocks = v.affine;
    settings.max_krylov_iterations = 5000;
    GlobalSolver solver(m, settings, false);
    for (const Handle& hd : m.handles)
      if (hd.kind == Handle::Kind::force)
        for (int i : hd.particles)
          m.particles.force.col(i) += hd.value / static_cast<double>(hd.particles.size());
    m.particles.x_prev = m.particles.x;
    m.particles.q_prev = m.particles.q;
    m.rods.edges.q_prev = m.rods.edges.q;
    const StepStats st = solver.solve(0, 0);
    EXPECT_TRUE(st.converged) << v.name;
    double w = 0;
    for (int i : m.handles[1].particles) w -= m.particles.x(2, i) - m.particles.rest_x(2, i);
    tip.push_back(w / static_cast<double>(m.handles[1].particles.size()));
    krylov.push_back(static_cast<double>(st.krylov_iterations) / st.newton_iterations);
    std::printf(
        "[ figure ] preconditioner %s: newton %d, krylov per newton %.1f, coarse DoF %d, "
        "tip %.7e m\n",
        v.name, st.newton_iterations, krylov.back(), solver.preconditioner().coarse_size(),
        tip.back());
  }
  for (std::size_t k = 1; k < tip.size(); ++k) EXPECT_NEAR(tip[k], tip[0], 1e-5 * tip[0]);
  EXPECT_LT(krylov[1], 0.5 * krylov[0]);  // the coarse space
  EXPECT_LT(krylov[3], 0.7 * krylov[1]);  // the rod lines
}

}  // namespace
}  // namespace pbdwood

namespace pbdwood {
namespace {

/// Releases the example cantilever from its static deflection under the tip load and steps it
/// with the global solver at h, no damping; returns the tip's z displacement after every step.
std::vector<double> free_vibration(double h, int steps) {
  const wood::Scene s = test::scene(Beam{}, pbd("static"), 1);
  Model m = build_lattice_model(s, resolve_numerics(s));
  GlobalSettings settings;
  settings.tolerance = 1e-8;
  GlobalSolver solver(m, settings, false);
  Particles& p = m.particles;
  RodEdges& edges = m.rods.edges;
  auto start_step = [&]() {
    p.x_prev = p.x;
    p.q_prev = p.q;
    edges.q_prev = edges.q;
  };
  const Handle& tip = m.handles[1];
  for (int i : tip.particles)
    p.force.col(i) = tip.value / static_cast<double>(tip.particles.size());
  start_step();
  solver.solve(0, 0);
  p.force.setZero();
  std::vector<double> w;
  for (int k = 0; k < steps; ++k) {
    start_step();
    solver.solve(h, 0);
    for (int i = 0; i < p.size(); ++i) {
      p.v.col(i) = (p.x.col(i) - p.x_prev.col(i)) / h;
      p.omega.col(i) = rotation_difference(p.q[i], p.q_prev[i]) / h;
    }
    for (int e = 0; e < edges.size(); ++e)
      edges.omega.col(e) = rotation_difference(edges.q[e], edges.q_prev[e]) / h;
    double z = 0;
    for (int i : tip.particles) z += p.x(2, i) - p.rest_x(2, i);
    w.push_back(z / static_cast<double>(tip.particles.size()));
  }
  return w;
}

TEST(GlobalSolver, ImplicitEulerDampsTheFirstBendingModeAsItsAmplificationFactor) {
  // Implicit Euler on an undamped oscillator multiplies the amplitude by 1 / sqrt(1 + (omega h)^2)
  // per step and advances the phase by atan(omega h). Released from its static deflection, the
  // cantilever's tip swings in its first bending mode; with no damping in the model, the decay
  // between successive minima is the integrator's alone. The frequency is set against
  // Euler-Bernoulli's first mode, omega = 1.875^2 sqrt(E_L I / (rho A)) / L^2 over the free
  // length, lowered by the model's static stiffness relative to beam theory (the frequency
  // follows sqrt(k)) and by shear (Timoshenko's correction for L / h = 10 is a few per cent).
  const wood::Material mat = wood::material_preset("sitka-spruce");
  const double L = 0.49, d = 0.05;  // free length from the clamp region's edge, depth
  const double omega_eb =
      1.875 * 1.875 * std::sqrt(mat.elastic.E_L * d * d / 12.0 / mat.density) / (L * L);
  for (double h : {1e-4, 4e-4}) {
    const int steps = static_cast<int>(std::round(0.02 / h));
    const std::vector<double> w = free_vibration(h, steps);
    // Successive local minima of the tip (it starts at its lowest point), each refined by the
    // parabola through its three samples (a period is only 15 steps at the larger h).
    std::vector<double> at, depth;
    for (int k = 1; k + 1 < steps; ++k)
      if (w[k] < w[k - 1] && w[k] <= w[k + 1]) {
        const double a = w[k - 1], b = w[k], c = w[k + 1];
        const double delta = 0.5 * (a - c) / (a - 2 * b + c);
        at.push_back(k + delta);
        depth.push_back(b - 0.25 * (a - c) * delta);
      }
    ASSERT_GE(at.size(), 2u) << "h " << h;
    const double span = at.back() - at.front();
    const double period_steps = span / static_cast<double>(at.size() - 1);
    // Implicit Euler's discrete oscillation: phase atan(omega h) per step.
    const double omega = std::tan(2 * M_PI / period_steps) / h;
    const double decay = std::pow(depth.back() / depth.front(), 1.0 / span);
    const double predicted = 1.0 / std::sqrt(1.0 + omega * omega * h * h);
    std::printf(
        "[ figure ] free vibration h=%.1e s: omega=%.1f rad/s (Euler-Bernoulli %.1f), "
        "amplitude per step %.6f, implicit Euler's 1/sqrt(1+(omega h)^2) %.6f, "
        "per period %.4f\n",
        h, omega, omega_eb, decay, predicted, std::pow(decay, period_steps));
    // The decay is the integrator's: per step within 2e-4 of the formula (the mode is not
    // purely one oscillator; higher modes decay faster and are gone after the first period).
    EXPECT_NEAR(decay, predicted, 2e-4) << "h " << h;
    // The frequency: below Euler-Bernoulli by the shear and the lattice's stiffness, within 10 %.
    EXPECT_NEAR(omega, omega_eb, 0.1 * omega_eb) << "h " << h;
  }
}

}  // namespace
}  // namespace pbdwood
