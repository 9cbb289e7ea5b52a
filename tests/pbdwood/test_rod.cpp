// A single Cosserat rod against beam theory: cantilever bending and torsion.
#include <gtest/gtest.h>

#include "pbdwood/model/quaternion.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/solver.hpp"

namespace pbdwood {
namespace {

using Eigen::Vector3d;

constexpr int kSegments = 50;
constexpr double kLength = 0.5, kSide = 0.01;  // [m]

/// A straight rod of spruce fibre along x, square section kSide^2, clamped at x = 0 (particle 0
/// fixed with a fixed ghost frame), without shape matching or orientation coupling.
Model make_rod() {
  Model m;
  m.material = wood::material_preset("sitka-spruce");
  const double l = kLength / kSegments;
  m.cell_size = Vector3d(l, kSide, kSide);
  Particles& p = m.particles;
  p.resize(kSegments + 1);
  Eigen::Matrix3Xi index(3, kSegments + 1);
  std::vector<int> chain;
  const double mass = m.material.density * m.cell_size.prod();
  for (int i = 0; i <= kSegments; ++i) {
    p.rest_x.col(i) = p.x.col(i) = p.x_prev.col(i) = Vector3d(i * l, 0, 0);
    p.mass[i] = mass;
    p.inv_mass[i] = i == 0 ? 0.0 : 1.0 / mass;
    p.radius[i] = 0.5 * l;
    p.inv_inertia[i] = i == 0 ? 0.0 : 1.0 / (0.4 * mass * 0.25 * l * l);
    index.col(i) = Eigen::Vector3i(i, 0, 0);
    chain.push_back(i);
  }
  finish_model(m, index, {chain}, ModelParts{false, false});
  Handle clamp;
  clamp.name = "root";
  clamp.particles = {0};
  m.handles.push_back(clamp);
  return m;
}

/// Quasi-static run: load ramped over 0.05 s, then settles. The rod is solved directly (Deul et
/// al. 2018), so one iteration is converged; 10 us substeps keep the O(h) lag of the quasi-static
/// response negligible.
Numerics rod_numerics(int substeps) {
  Numerics n;
  n.method = Numerics::Method::gauss_seidel;
  n.dt_s = 1e-3;
  n.substeps = substeps;
  n.iterations = 1;
  n.damping_per_s = 100;
  return n;
}

double run_cantilever(int substeps, double& reaction_z) {
  Model m = make_rod();
  Handle tip;
  tip.name = "tip";
  tip.kind = Handle::Kind::force;
  tip.particles = {kSegments};
  tip.value = Vector3d(0, 0, -1.0);
  tip.ramp_s = 0.05;
  m.handles.push_back(tip);
  Solver s(m, rod_numerics(substeps));
  while (s.time() < 0.4) s.step();
  EXPECT_TRUE(s.at_rest());
  reaction_z = s.handle_state(0).reaction.z();
  return -m.particles.x(2, kSegments);
}

TEST(CosseratRod, CantileverMatchesBeamTheory) {
  const Model m = make_rod();
  const double E = m.split.rod_modulus, A = kSide * kSide, I = std::pow(kSide, 4) / 12;
  // Euler-Bernoulli plus the shear term; the rod's shear stiffness equals its axial E A
  // (lattice_builder.cpp), and the discrete midpoint rule adds a relative 1 / (2 N^2) = 2e-4.
  const double expected = 1.0 * std::pow(kLength, 3) / (3 * E * I) + 1.0 * kLength / (E * A);
  double reaction = 0;
  const double deflection = run_cantilever(100, reaction);
  EXPECT_NEAR(deflection, expected, 0.02 * expected);
  // The clamp carries the load: global equilibrium at rest.
  EXPECT_NEAR(reaction, 1.0, 0.01);
}

TEST(CosseratRod, TwistMatchesSaintVenant) {
  Model m = make_rod();
  const double torque = 0.05;  // [N m]
  // Torque on the last edge about the fibre axis.
  const int last = m.rods.stretch_shear.back().edge;
  for (const auto& s : m.rods.stretch_shear)
    if (s.p1 == kSegments) m.rods.edges.torque.col(s.edge) = Vector3d(torque, 0, 0);
  Solver s(m, rod_numerics(100));
  while (s.time() < 0.3) s.step();
  const Eigen::Quaterniond rel = m.rods.edges.q[last] * m.rods.edges.rest_q[last].conjugate();
  const double angle = 2 * std::atan2(rel.vec().dot(Vector3d::UnitX()), rel.w());
  // Twist accumulates over the bend-twist chain from the clamp frame to the centre of the last
  // edge: (N - 1/2) l; torsion constant of a square, Roark Table 10.7: J = 0.1406 a^4.
  const double a = kSide, J = a * a * a * a * (1.0 / 3 - 0.21 * (1 - 1.0 / 12));
  const double expected =
      torque * (kSegments - 0.5) * (kLength / kSegments) / (m.split.rod_shear_modulus * J);
  EXPECT_NEAR(angle, expected, 0.02 * expected);
}

}  // namespace
}  // namespace pbdwood
