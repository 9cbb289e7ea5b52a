// The solver across changes of topology (Solver::remove_group_member, Solver::cut_rod_edge): a
// step after cuts is the step a solver built fresh on the cut model takes, and a beam severed
// across its whole section lets its free end go as a free body under its load.
#include <gtest/gtest.h>

#include <cstdio>

#include "cantilever_fixture.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/solver.hpp"
#include "topology_fixture.hpp"

namespace pbdwood {
namespace {

using Eigen::Vector3d;

/// The example cantilever at 2 cm, its load applied at once, stepped by the global solver.
struct SevereScene {
  wood::Scene scene;
  Numerics numerics;
  explicit SevereScene(double tolerance, double dt = 1.0 / 60) {
    test::Beam b;
    b.ramp = 0;
    b.clamp = 0.02;
    b.load = 0.02;
    scene = test::scene(b, R"({"preset": "interactive", "spacing_m": 0.02})", 1);
    numerics = resolve_numerics(scene);
    numerics.tolerance = tolerance;
    numerics.dt_s = dt;
  }
};

/// Cuts through the solver across x = x0, in the whole section or (notch) its upper half.
test::CutCount sever(Solver& s, double x0, bool notch) {
  return test::cut_across_plane(
      s.model(), Vector3d(x0, 0, 0), Vector3d::UnitX(),
      [&](const Vector3d& X) { return !notch || X.z() > 0.025; },
      [&](int g, int i) { return s.remove_group_member(g, i); },
      [&](int e) { return s.cut_rod_edge(e); });
}

TEST(Topology, StepAfterCutsEqualsAFreshSolverOnTheCutModel) {
  // Three frames of the sudden load, a notch through the upper half at mid-span, then one more
  // frame: by the solver that lived through the cut (its preconditioner built before it) and by
  // one built on a copy of the cut model. Both converge to 1e-10 in relative residual, so their
  // states agree to ~1e-9 of the frame's displacement; 1e-7 leaves room for the conditioning.
  const SevereScene s(1e-10);
  Model lived = build_lattice_model(s.scene, s.numerics);
  Solver a(lived, s.numerics);
  for (int k = 0; k < 3; ++k) a.step();
  const test::CutCount cut = sever(a, 0.25, true);
  EXPECT_GT(cut.members, 0);
  EXPECT_GT(cut.edges, 0);
  Model fresh_model = lived;
  Solver b(fresh_model, s.numerics);
  const Eigen::Matrix3Xd x0 = lived.particles.x;
  a.step();
  b.step();
  const double moved = (lived.particles.x - x0).cwiseAbs().maxCoeff();
  const double differ = (lived.particles.x - fresh_model.particles.x).cwiseAbs().maxCoeff();
  std::printf(
      "[ figure ] cut %d links and %d rod edges; frame moved %.3e m, the two differ by "
      "%.3e m; CG iterations: lived %d, fresh %d\n",
      cut.members, cut.edges, moved, differ, a.convergence().krylov_iterations.back(),
      b.convergence().krylov_iterations.back());
  EXPECT_GT(moved, 1e-5);
  EXPECT_LT(differ, 1e-7 * moved);
  EXPECT_TRUE(a.convergence().unconverged_steps == 0 && b.convergence().unconverged_steps == 0);
}

TEST(Topology, SeveredEndMovesAsAFreeBodyUnderItsLoad) {
  // Severed across x = 0.25 m at rest, the outer half carries the tip load F alone: no term joins
  // it to the clamped half, so its momentum grows as F t exactly (implicit Euler conserves the
  // momentum of a free body: the internal forces of translation-invariant terms sum to zero),
  // to the solver's tolerance. Undamped steps of 1 ms. Uncut, the clamp holds the beam and the
  // same part's momentum stays far below F t.
  for (const bool cut : {true, false}) {
    SevereScene s(1e-10, 1e-3);
    s.numerics.damping_per_s = 0;
    s.numerics.substeps = 1;
    Model m = build_lattice_model(s.scene, s.numerics);
    Solver solver(m, s.numerics);
    if (cut) {
      const test::CutCount c = sever(solver, 0.25, false);
      EXPECT_EQ(c.edges, 9);  // 3 x 3 rods at 2 cm
    }
    const std::vector<unsigned char> cut_edges = m.rods.edges.cut;
    const std::vector<Eigen::Quaterniond> q0 = m.rods.edges.q;
    for (int k = 0; k < 20; ++k) solver.step();
    Vector3d momentum = Vector3d::Zero();
    for (int i = 0; i < m.particles.size(); ++i)
      if (m.particles.rest_x(0, i) > 0.25) momentum += m.particles.mass[i] * m.particles.v.col(i);
    const Vector3d impulse(0, 0, -50.0 * solver.time());
    std::printf("[ figure ] %s: momentum of the outer half %.6e N s, F t = %.6e N s\n",
                cut ? "severed" : "whole", momentum.z(), impulse.z());
    if (cut) {
      EXPECT_LT((momentum - impulse).norm(), 1e-6 * impulse.norm());
      for (int e = 0; e < m.rods.edges.size(); ++e) {
        if (!cut_edges[e]) continue;
        EXPECT_TRUE(m.rods.edges.q[e].isApprox(q0[e], 0)) << "edge " << e;
      }
    } else {
      EXPECT_LT(std::abs(momentum.z()), 0.5 * impulse.norm());
    }
  }
}

}  // namespace
}  // namespace pbdwood
