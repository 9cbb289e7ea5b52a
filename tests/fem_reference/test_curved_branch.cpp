// A curved branch with curved grain: a quarter ring (tests/fem_reference/meshes/quarter_ring.geo,
// hexahedra from gmsh) of centroidal radius R = 0.3 m and rectangular section t = 0.05 m (radial)
// x w = 0.04 m (axial), fibres following the arc (fibers.type "arc" about the z axis: L
// tangential, R radial, T = z), Sitka spruce preset. Clamped at angle 0 (physical surface
// "root"), loaded at angle pi/2 by an in-plane force F spread uniformly over the end face
// (physical surface "tip"). The tip displacement along F is compared with Castigliano's theorem
// for the thick curved bar.
//
// Theory: Castigliano's theorem with the complementary energy of a statically admissible (up to
// the shear profile) stress field of the thick curved bar (Boresi & Schmidt, "Advanced Mechanics
// of Materials", 6th ed., Wiley 2003, ch. 9, curved beams: Winkler-Bach circumferential stress,
// radial stress from radial equilibrium, energy of a thick curved bar).
// Section at angle theta, centroid c = R (cos, sin), radial n = (cos, sin), tangent
// t = (-sin, cos). Statics of the part beyond the section (the tip load at p = (0, R)):
//   N = F . t,   V = F . n,   M = ((p - c) x F)_z = -R cos(theta) F_y - R (1 - sin(theta)) F_x.
// 1. Circumferential stress (Winkler: plane sections stay plane, the strain is hyperbolic):
//    sigma_t(r) = E_L (a / r + b), N = int sigma_t dA = E_L (a A_1 + b A),
//    M = int sigma_t (r - R) dA = -E_L a A_1 e, A = t w, A_1 = int dA / r = w ln(r_o / r_i),
//    e = R - A / A_1 (centroid to neutral axis). (Boresi's energy N^2/(2AE) + M^2/(2AeER)
//    - MN/(AER) is the integral of sigma_t^2 / (2 E) of this stress; it is integrated from the
//    stress here so that no sign convention of M can slip.)
// 2. Radial stress: radial equilibrium d(r sigma_r)/dr = sigma_t - d tau / d theta with
//    tau = V f(r) / w, f = (6 / t) s (1 - s), s = (r - r_i) / t, dV/dtheta = N:
//    r sigma_r = E_L (a ln(r / r_i) + b (r - r_i)) - (N / w)(3 s^2 - 2 s^3), zero on both faces.
//    Winkler's theory drops it; in wood it is not negligible because E_R / E_L = 0.078: for
//    bending its energy relative to the bending energy is about (t / R)^2 E_L / (10 E_R)
//    = 3.6 % here (sigma_r ~ M (t^2/4 - y^2) / (2 R I)).
// 3. Shear: alpha V^2 / (2 G A), alpha = 6/5 (rectangle, parabolic tau).
// Energy per unit angle: int [S_LL sigma_t^2 / 2 + S_LR sigma_t sigma_r + S_RR sigma_r^2 / 2]
// r dA + alpha V^2 R / (2 G_LR A), with the orthotropic compliance S_LL = 1/E_L,
// S_RR = 1/E_R, S_LR = -nu_LR / E_L (sigma_z = 0: the faces z = 0, w are free). The bending
// plane is the L-R plane (the ring's plane), so the shear modulus is G_LR. Both integrals by
// composite Simpson (200 intervals across t, 400 over theta; smooth integrands, error < 1e-9).
// Castigliano's displacement along F is 2 U / |F|, work-conjugate to the uniform tip traction,
// i.e. to the FE area mean of u over the tip face, projected on F.
//
// Tolerance 1 %: the stress field is admissible up to the parabolic shear profile (the exact
// tangential equilibrium of a curved bar skews it by O(t / R)), and the clamp (every root DoF
// fixed) and the uniform end traction give end effects of ~0.2 % (the straight cantilever,
// test_cantilever.cpp). A complementary-energy estimate bounds the compliance from above and
// the displacement FE from below, so the FE is expected slightly below it (measured -0.4 %).
// The radial-stress term (+3.3 %) is larger than the tolerance, so the test checks it.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_test_scenes.hpp"
#include "wood/fibre_file.hpp"
#include "wood/material.hpp"

using namespace fem_reference;
namespace fs = std::filesystem;

namespace {

constexpr double k_R = 0.3, k_t = 0.05, k_w = 0.04;  // quarter_ring.geo defaults [m]
const Eigen::Vector3d k_force(-30, -40, 0);          // [N] at the tip, in the ring's plane

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

/// Complementary energy U(F) of the thick curved bar: Winkler's circumferential stress, the
/// radial stress that equilibrium then requires (optional) and the parabolic shear stress.
double curved_bar_energy(const wood::OrthotropicElasticity& e, const Eigen::Vector3d& F,
                         bool radial_stress) {
  const double ri = k_R - k_t / 2, ro = k_R + k_t / 2;
  const double A = k_t * k_w, A1 = k_w * std::log(ro / ri), ecc = k_R - A / A1;
  const double alpha = 6.0 / 5.0;
  const double S_LL = 1 / e.E_L, S_RR = 1 / e.E_R, S_LR = -e.nu_LR / e.E_L;  // compliance
  const auto simpson = [](auto&& f, double lo, double hi, int n) {
    const double h = (hi - lo) / n;
    double sum = f(lo) + f(hi);
    for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4 : 2) * f(lo + i * h);
    return sum * h / 3;
  };
  const auto density = [&](double th) {  // energy per unit angle
    const double N = -F[0] * std::sin(th) + F[1] * std::cos(th);
    const double V = F[0] * std::cos(th) + F[1] * std::sin(th);
    const double M = -k_R * std::cos(th) * F[1] - k_R * (1 - std::sin(th)) * F[0];
    const double a = -M / (e.E_L * A1 * ecc);
    const double b = (N / e.E_L - a * A1) / A;
    const auto normal = [&](double r) {
      const double sigma_t = e.E_L * (a / r + b);
      // Radial equilibrium d(r sigma_r)/dr = sigma_theta - d tau / d theta, tau = V f(r) / w with
      // the parabolic profile f = (6 / t) s (1 - s), s = (r - r_i) / t, and dV/dtheta = N:
      // r sigma_r = int_ri^r (sigma_theta - N f / w) dr', zero on both faces.
      const double s_ = (r - ri) / k_t;
      const double sigma_r = radial_stress ? (e.E_L * (a * std::log(r / ri) + b * (r - ri)) -
                                              N / k_w * (3 * s_ * s_ - 2 * s_ * s_ * s_)) /
                                                 r
                                           : 0.0;
      return (0.5 * S_LL * sigma_t * sigma_t + S_LR * sigma_t * sigma_r +
              0.5 * S_RR * sigma_r * sigma_r) *
             k_w * r;
    };
    return simpson(normal, ri, ro, 200) + alpha * V * V / (2 * e.G_LR * A) * k_R;
  };
  return simpson(density, 0.0, std::numbers::pi / 2, 400);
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

BranchResult solve(const wood::Scene& scene) {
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

BranchResult solve(unsigned int n) { return solve(branch_scene(n)); }

double castigliano(bool radial_stress = true) {
  const auto& e = wood::material_preset("sitka-spruce").elastic;
  return 2 * curved_bar_energy(e, k_force, radial_stress) / k_force.norm();
}

}  // namespace

TEST(CurvedBranch, TipDeflectionMatchesCastiglianoForTheThickCurvedBar) {
  const auto& e = wood::material_preset("sitka-spruce").elastic;
  const double reference = castigliano();
  const double straight = 2 * straight_beam_energy(e, k_force) / k_force.norm();
  const double winkler_only = castigliano(false);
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
                << r.along_force << " m, Castigliano (thick curved bar) " << reference << " m, "
                << std::showpos << 100 * (r.along_force / reference - 1) << std::noshowpos
                << " %\n";
  }
  if (root())
    std::cout << "  without the radial-stress energy (Winkler alone): " << winkler_only << " m ("
              << std::showpos << 100 * (winkler_only / reference - 1) << std::noshowpos
              << " %); straight-beam bending energy instead: " << straight << " m (" << std::showpos
              << 100 * (straight / reference - 1) << std::noshowpos << " %)\n";
  EXPECT_LT(std::abs(d[2] - d[1]), std::abs(d[1] - d[0]));
  EXPECT_LT(std::abs(d[2] / reference - 1), 0.01);
  // The radial term matters for wood: Winkler alone is further off than the tolerance.
  EXPECT_GT(std::abs(d[2] / winkler_only - 1), 0.01);
}

// An arc axis through a quadrature point (the cell centres of a 20 x 2 x 2 Q2 beam lie on the
// line y = z = 0.0125) is refused naming the file and key, on every rank.
TEST(CurvedBranch, ArcAxisThroughTheBodyIsRefused) {
  wood::Scene s = fem_test::cantilever();
  s.fibers.type = wood::FiberField::Type::arc;
  s.fibers.center = Eigen::Vector3d(0, 0.0125, 0.0125);
  s.fibers.axis = Eigen::Vector3d::UnitX();
  ProblemSettings settings;
  settings.cells = {{20, 2, 2}};
  settings.load_steps = 1;
  VerificationHooks hooks;
  hooks.surface_loads = {"tip"};  // fem_test::cantilever() loads its end face
  try {
    OrthotropicProblem<3> problem(s, settings, MPI_COMM_WORLD, hooks);
    problem.run();
    FAIL() << "accepted an arc axis through the body";
  } catch (const wood::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(s.file.string() + ": fibers.center: "), std::string::npos)
        << e.what();
  }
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
  EXPECT_LT(std::abs(extrapolated / reference - 1), 0.01);
}

// The same ring with its grain read from a file: the arc frame sampled every 5 mm (a CSV,
// wood/fibre_file.hpp) and interpolated at the quadrature points. The interpolation's angle
// error is first order, about h / r = 0.005 / 0.275 ~ 0.02 rad at worst between samples (far less
// on average), and a rotation delta of the grain in the bending plane changes the compliance
// 1/E(delta) by about delta^2 (E_L / G_LR - 2 nu_LR) ~ 16 delta^2 (Lekhnitskii's off-axis
// modulus): under 1e-3 even at the worst angle everywhere. Tolerance 0.2 %.
TEST(CurvedBranch, GrainReadFromAFileGivesTheSameDeflection) {
  const fs::path csv = fs::temp_directory_path() / "fem-curved-branch-grain.csv";
  wood::Scene scene = branch_scene(2);
  if (root()) {
    std::ofstream out(csv);
    out.precision(17);
    out << "x,y,z,Lx,Ly,Lz,Rx,Ry,Rz\n";
    for (double x = -0.01; x <= k_R + k_t; x += 0.005)
      for (double y = -0.01; y <= k_R + k_t; y += 0.005)
        for (double z = -0.005; z <= k_w + 0.005; z += 0.005) {
          // The ring and one sample spacing about it (away from the arc's axis).
          if (std::abs(std::hypot(x, y) - k_R) > k_t / 2 + 0.01) continue;
          const Eigen::Matrix3d Q = scene.fibers.frame_at({x, y, z});
          out << x << "," << y << "," << z;
          for (int c = 0; c < 2; ++c)
            for (int a = 0; a < 3; ++a) out << "," << Q(a, c);
          out << "\n";
        }
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const double procedural = solve(2).along_force;
  wood::FiberField sampled;
  sampled.type = wood::FiberField::Type::file;
  sampled.file = csv;
  sampled.samples = wood::read_fibre_file(csv, {}, "test: ");
  scene.fibers = sampled;
  const double from_file = solve(scene).along_force;
  if (root())
    std::cout << "  grain from the file: tip along F " << from_file << " m, arc " << procedural
              << " m (" << std::showpos << 100 * (from_file / procedural - 1) << std::noshowpos
              << " %)\n";
  EXPECT_NEAR(from_file / procedural, 1.0, 0.002);
}
