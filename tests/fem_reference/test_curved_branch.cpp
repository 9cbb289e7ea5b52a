// A curved branch with curved grain: a quarter ring (tests/fem_reference/meshes/quarter_ring.geo,
// hexahedra from gmsh) of centroidal radius R = 0.3 m and rectangular section t = 0.05 m (radial)
// x w = 0.04 m (axial), fibres following the arc (fibers.type "arc" about the z axis: L
// tangential, R radial, T = z), Sitka spruce preset. Clamped at angle 0 (physical surface
// "root"), loaded at angle pi/2 by an in-plane force F spread uniformly over the end face
// (physical surface "tip"). The tip displacement along F is compared with Castigliano's theorem
// for the thick curved bar.
//
// Theory (Boresi & Schmidt, "Advanced Mechanics of Materials", 6th ed., Wiley 2003, ch. 9,
// curved beams: Winkler-Bach circumferential stress and the energy of a thick curved bar).
// Section at angle theta, centroid c = R (cos, sin), radial n = (cos, sin), tangent
// t = (-sin, cos). Statics of the part beyond the section (the tip load at p = (0, R)):
//   N = F . t,   V = F . n,   M = ((p - c) x F)_z = -R cos(theta) F_y - R (1 - sin(theta)) F_x.
// Winkler: plane sections stay plane in the curved bar, so the circumferential strain is
// hyperbolic, sigma(r) = E_L (a / r + b); N = int sigma dA = E_L (a A_1 + b A) and
// M = int sigma (r - R) dA = -E_L a A_1 e, with A = t w, A_1 = int dA / r = w ln(r_o / r_i),
// e = R - A / A_1 (the distance from the centroid to the neutral axis). The complementary
// energy per unit angle is int sigma^2 / (2 E_L) r dA = E_L / 2 (a^2 A_1 + 2 a b A + b^2 R A)
// (this is Boresi's N^2/(2AE) + M^2/(2AeER) - MN/(AER) per unit length times R, computed here
// from the stress itself so that no sign convention of M can slip), plus the shear energy
// alpha V^2 / (2 G A) R per unit angle, alpha = 6/5 for the rectangle (Boresi ch. 5 form
// factor). The bending plane is the L-R plane (the ring's plane), so E = E_L and G = G_LR.
// U(F) is quadratic; Castigliano's displacement along F is delta_F = dU/dF . F / |F| = 2 U / |F|,
// which is work-conjugate to the uniform tip traction, i.e. to the FE area mean of u over the
// tip face, projected on F. U is integrated over theta with composite Simpson, 4000 intervals
// (the integrand is a trigonometric polynomial; error < 1e-12 relative).
//
// Tolerance. Winkler's theory neglects the radial normal stress sigma_r that the curvature
// needs for equilibrium (d(r sigma_r)/dr = sigma_theta - N/A... of order M / (R t w)), and
// spruce is soft radially (E_R / E_L = 0.078): the neglected energy relative to the bending
// energy is about (t / (4 R))^2 E_L / E_R ~ 2.2 % x a profile factor below 1 (sigma_r is
// parabolic across t). The clamp (every root DoF fixed, warping and Poisson contraction
// suppressed) and the uniform end traction add end effects of ~0.2 % (the straight cantilever,
// test_cantilever.cpp). So the FE must agree within 2 %, from the compliant side (the
// neglected radial compliance makes the true structure softer than Winkler's), and converge
// under refinement (n = 1, 2, 4 cells through t: differences shrinking).
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <vector>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_test_scenes.hpp"
#include "wood/material.hpp"

using namespace fem_reference;
namespace fs = std::filesystem;

namespace {

constexpr double k_R = 0.3, k_t = 0.05, k_w = 0.04;  // quarter_ring.geo defaults [m]
const Eigen::Vector3d k_force(-30, -40, 0);          // [N] at the tip, in the ring's plane

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

/// Complementary energy U(F) of the Winkler curved bar with axial, bending and shear terms.
double curved_bar_energy(const wood::OrthotropicElasticity& e, const Eigen::Vector3d& F) {
  const double ri = k_R - k_t / 2, ro = k_R + k_t / 2;
  const double A = k_t * k_w, A1 = k_w * std::log(ro / ri), ecc = k_R - A / A1;
  const double alpha = 6.0 / 5.0;
  const auto density = [&](double th) {  // energy per unit angle
    const double N = -F[0] * std::sin(th) + F[1] * std::cos(th);
    const double V = F[0] * std::cos(th) + F[1] * std::sin(th);
    const double M = -k_R * std::cos(th) * F[1] - k_R * (1 - std::sin(th)) * F[0];
    const double a = -M / (e.E_L * A1 * ecc);
    const double b = (N / e.E_L - a * A1) / A;
    return e.E_L / 2 * (a * a * A1 + 2 * a * b * A + b * b * k_R * A) +
           alpha * V * V / (2 * e.G_LR * A) * k_R;
  };
  const int n = 4000;
  const double h = std::numbers::pi / 2 / n;
  double sum = density(0) + density(std::numbers::pi / 2);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4 : 2) * density(i * h);
  return sum * h / 3;
}

/// The same energy with straight-beam bending M^2 / (2 E I) (no curvature terms): what the
/// curved-bar terms change, printed for scale.
double straight_beam_energy(const wood::OrthotropicElasticity& e, const Eigen::Vector3d& F) {
  const double A = k_t * k_w, I = k_w * k_t * k_t * k_t / 12, alpha = 6.0 / 5.0;
  const int n = 4000;
  const double h = std::numbers::pi / 2 / n;
  const auto density = [&](double th) {
    const double N = -F[0] * std::sin(th) + F[1] * std::cos(th);
    const double V = F[0] * std::cos(th) + F[1] * std::sin(th);
    const double M = -k_R * std::cos(th) * F[1] - k_R * (1 - std::sin(th)) * F[0];
    return (M * M / (2 * e.E_L * I) + N * N / (2 * e.E_L * A) + alpha * V * V / (2 * e.G_LR * A)) *
           k_R;
  };
  double sum = density(0) + density(std::numbers::pi / 2);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4 : 2) * density(i * h);
  return sum * h / 3;
}

wood::Scene branch_scene(unsigned int n) {
  wood::Scene s;
  s.name = "curved-branch";
  s.file = "curved-branch n=" + std::to_string(n) + " (built in code)";
  s.geometry.type = wood::Geometry::Type::mesh;
  s.geometry.mesh_file =
      fs::path(PBDWOOD_FEM_MESH_DIR) / ("quarter_ring_n" + std::to_string(n) + ".msh");
  s.fibers.type = wood::FiberField::Type::arc;
  s.fibers.center = Eigen::Vector3d::Zero();
  s.fibers.axis = Eigen::Vector3d::UnitZ();
  s.material = wood::material_preset("sitka-spruce");
  wood::Support clamp;
  clamp.name = "root";
  clamp.physical_group = "root";
  s.supports.push_back(clamp);
  wood::Load tip;
  tip.name = "tip";
  tip.type = wood::Load::Type::force;
  tip.physical_group = "tip";
  tip.value = k_force;
  s.loads.push_back(tip);
  s.end_time_s = 1;
  return s;
}

struct BranchResult {
  double along_force;  // FE tip displacement (area mean) projected on F [m]
  RunResult run;
};

BranchResult solve(unsigned int n) {
  const wood::Scene scene = branch_scene(n);
  ProblemSettings s = settings_from_scene(scene);
  s.degree = 2;
  s.load_steps = 1;
  s.damage = false;
  s.linear.relative_tolerance = 1e-12;
  OrthotropicProblem<3> problem(scene, s, MPI_COMM_WORLD);
  BranchResult r;
  r.run = problem.run();
  r.along_force = r.run.handle("tip").displacement_m.back().dot(k_force.normalized());
  return r;
}

double castigliano() {
  const auto& e = wood::material_preset("sitka-spruce").elastic;
  return 2 * curved_bar_energy(e, k_force) / k_force.norm();
}

}  // namespace

TEST(CurvedBranch, TipDeflectionMatchesCastiglianoForTheThickCurvedBar) {
  const auto& e = wood::material_preset("sitka-spruce").elastic;
  const double reference = castigliano();
  const double straight = 2 * straight_beam_energy(e, k_force) / k_force.norm();
  std::vector<double> d;
  for (const unsigned int n : {1u, 2u, 4u}) {
    const BranchResult r = solve(n);
    d.push_back(r.along_force);
    EXPECT_EQ(r.run.newton_iterations, 1u);
    // The clamp holds the load (equilibrium of the whole branch).
    EXPECT_LT((r.run.handle("root").reaction_force_N.back() + k_force).norm(),
              1e-6 * k_force.norm());
    if (root())
      std::cout << std::setprecision(6) << "  n = " << n << " (" << r.run.cells << " cells, "
                << r.run.dofs << " DoFs, " << r.run.ranks << " ranks): tip along F "
                << r.along_force << " m, Castigliano (Winkler) " << reference << " m, "
                << std::showpos << 100 * (r.along_force / reference - 1) << std::noshowpos
                << " %\n";
  }
  if (root())
    std::cout << "  straight-beam energy instead of Winkler's: " << straight << " m ("
              << std::showpos << 100 * (straight / reference - 1) << std::noshowpos << " %)\n";
  EXPECT_LT(std::abs(d[2] - d[1]), std::abs(d[1] - d[0]));
  EXPECT_LT(std::abs(d[2] / reference - 1), 0.02);
}

// n = 1, 2, 4, 8 (label sweep): monotone convergence and the observed order.
TEST(CurvedBranchSweep, ConvergesUnderRefinement) {
  const double reference = castigliano();
  std::vector<double> d;
  for (const unsigned int n : {1u, 2u, 4u, 8u}) {
    const BranchResult r = solve(n);
    d.push_back(r.along_force);
    if (root())
      std::cout << std::setprecision(8) << "  n = " << n << " (" << r.run.dofs
                << " DoFs): " << r.along_force << " m, " << std::showpos << std::setprecision(4)
                << 100 * (r.along_force / reference - 1) << std::noshowpos << " %, wall "
                << r.run.wall_time_s << " s\n";
  }
  const std::size_t k = d.size() - 1;
  const double rate =
      std::log(std::abs(d[k - 1] - d[k - 2]) / std::abs(d[k] - d[k - 1])) / std::log(2.0);
  const double extrapolated = d[k] + (d[k] - d[k - 1]) / (std::pow(2.0, rate) - 1);
  if (root())
    std::cout << "  observed rate " << rate << ", Richardson " << extrapolated
              << " m = " << std::showpos << 100 * (extrapolated / reference - 1) << std::noshowpos
              << " % of Castigliano\n";
  for (std::size_t i = 2; i < d.size(); ++i)
    EXPECT_LT(std::abs(d[i] - d[i - 1]), std::abs(d[i - 1] - d[i - 2]));
  EXPECT_LT(std::abs(extrapolated / reference - 1), 0.02);
}
