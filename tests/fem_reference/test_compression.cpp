// Compression plasticity (fem_reference/constitutive.hpp, A): crushing along L, R and T follows
// the uniaxial law k(alpha) of its axis, leaves the permanent strain eps - sigma / E, unloads at
// the intact modulus, and the return mapping's tangent C_ep is the derivative of the stress
// update.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "fem_reference/constitutive.hpp"
#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/voigt.hpp"
#include "fem_test_point.hpp"
#include "fem_test_scenes.hpp"

using namespace fem_reference;

namespace {

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

const wood::Material& spruce() {
  static const wood::Material m = wood::material_preset("sitka-spruce");
  return m;
}

/// Material axis a (0 = L, 1 = R, 2 = T) along world x.
wood::FiberField axis_along_x(int a) {
  if (a == 0) return fem_test::fibers({1, 0, 0}, {0, 1, 0});
  if (a == 1) return fem_test::fibers({0, 1, 0}, {1, 0, 0});
  return fem_test::fibers({0, 1, 0}, {0, 0, 1});  // T = L x R = x
}

double modulus(int a) {
  const auto& e = spruce().elastic;
  return a == 0 ? e.E_L : (a == 1 ? e.E_R : e.E_T);
}

/// Uniaxial stress sigma(eps) < 0 of the law along axis a: elastic to -k(0) / E, then
/// eps = sigma / E - alpha with -sigma = k(alpha); on each linear piece of k the slope is
/// E H / (E + H) (Simo & Hughes 1998, eq. 1.4.11 for 1D linear hardening).
double uniaxial_law(int a, double eps) {
  const CompressionHardening k = compression_laws(spruce())[static_cast<std::size_t>(a)];
  const double E = modulus(a);
  const double strain = -eps;  // > 0 in compression
  if (strain <= k.yield / E) return -E * strain;
  const double strain_D = k.yield / E + k.plateau_modulus * k.densification_strain / E +
                          k.densification_strain;  // total strain at alpha = alpha_D
  if (strain <= strain_D) {
    const double H = k.plateau_modulus;
    return -(k.yield + E * H / (E + H) * (strain - k.yield / E));
  }
  const double H = k.plateau_modulus + k.densification_modulus;
  return -(k.stress(k.densification_strain) + E * H / (E + H) * (strain - strain_D));
}

/// One Q1 cell, 10 mm, material axis `a` along x, compressed to `strain_end` over `steps` by
/// u_x at the x = a vertices (3-2-1 supports, lateral faces free).
RunResult one_element(int a, double strain_end, unsigned int steps) {
  const double h = 0.01;
  wood::Scene scene = fem_test::box_scene("one-element", {h, h, h});
  scene.material = spruce();
  scene.fibers = axis_along_x(a);
  ProblemSettings s;
  s.degree = 1;
  s.cells = {{1, 1, 1}};
  s.load_steps = steps;
  s.damage = true;
  VerificationHooks hooks;
  hooks.record_field_statistics = true;
  fem_test::constrain_uniaxial_bar(hooks, Eigen::Vector3d::Constant(h), strain_end * h);
  OrthotropicProblem<3> problem(scene, s, MPI_COMM_WORLD, hooks);
  return problem.run();
}

/// The FE element against the law at every converged step, and no damage.
void check_axis(int a, double strain_end, unsigned int steps) {
  const RunResult r = one_element(a, strain_end, steps);
  ASSERT_FALSE(r.stopped) << r.stop_message;
  const double f = compression_laws(spruce())[static_cast<std::size_t>(a)].yield;
  double worst = 0;
  unsigned int yielded = 0, max_its = 0;
  for (std::size_t k = 1; k < r.steps.size(); ++k) {
    const auto& st = r.steps[k];
    const double eps = st.stats.mean_strain[0][0], sigma = st.stats.mean_stress[0][0];
    worst = std::max(worst, std::abs(sigma - uniaxial_law(a, eps)) / f);
    if (-eps > f / modulus(a)) ++yielded;
    max_its = std::max(max_its, st.newton_iterations);
    EXPECT_EQ(st.max_damage, 0.0) << "crushing must not damage";
    EXPECT_LT(std::abs(st.stats.mean_stress[1][1]) + std::abs(st.stats.mean_stress[2][2]),
              1e-9 * f);
  }
  if (root())
    std::cout << "  one element, compression along "
              << "LRT"[a] << " to " << strain_end << ": max |sigma - law| / f = " << worst << ", "
              << yielded << " steps past yield, at most " << max_its << " Newton its per step\n";
  // The return mapping is exact on each linear piece of k and the element is homogeneous, so the
  // law holds to the Newton tolerance (1e-8 of the step's first residual) and round-off.
  EXPECT_LT(worst, 1e-7);
  EXPECT_GT(yielded, steps / 2);
  // With the consistent tangent C_ep, Newton ends in a few iterations per step; the secant-like
  // elastic tangent would need tens on the plateau.
  EXPECT_LE(max_its, 4u);
}

}  // namespace

// Along the grain: elastic to f_c0, then the plateau sigma = -f_c0 (kink bands) to 5 x the yield
// strain.
TEST(Compression, OneElementAlongLFollowsThePlateau) {
  const double e0 = spruce().strength.f_c0 / spruce().elastic.E_L;
  check_axis(0, -5 * e0, 20);
}

// Across the grain (R and T): elastic to f_c90, the plateau to alpha_D, then densification at
// the slope E H_d / (E + H_d). The strain runs past alpha_D by 0.1.
TEST(Compression, OneElementAlongRFollowsPlateauAndDensification) {
  const double alpha_D = compression_laws(spruce())[1].densification_strain;
  check_axis(1, -(alpha_D + 0.1), 40);
}
TEST(Compression, OneElementAlongTFollowsPlateauAndDensification) {
  const double alpha_D = compression_laws(spruce())[2].densification_strain;
  check_axis(2, -(alpha_D + 0.1), 40);
}

namespace {

using Point = fem_test::MaterialPoint;

Point point(const Eigen::Matrix3d& frame) { return fem_test::material_point(spruce(), frame); }

/// Uniaxial stress along material axis a at one point (grain frame = world frame): the other five
/// strain components solve sigma = 0 by Newton on the point's own tangent. Returns the stress
/// sigma_aa and writes the trial history.
double uniaxial_point(const Point& p, int a, double eps_aa, const PointHistory& committed,
                      PointHistory& trial, dealii::SymmetricTensor<2, 3>& eps) {
  const unsigned int i = static_cast<unsigned int>(a);
  eps[i][i] = eps_aa;
  for (int it = 0; it < 30; ++it) {
    const ConstitutiveResponse r = evaluate(p.model, eps, committed, trial, 1.0);
    const wood::Vector6d s = stress_to_voigt(r.stress);
    const wood::Matrix6d T = stiffness_to_voigt(r.tangent);
    Eigen::Matrix<double, 5, 5> J;
    Eigen::Matrix<double, 5, 1> res;
    int row = 0;
    for (int I = 0; I < 6; ++I) {
      if (I == a) continue;
      res[row] = s[I];
      int col = 0;
      for (int K = 0; K < 6; ++K) {
        if (K == a) continue;
        J(row, col++) = T(I, K);
      }
      ++row;
    }
    if (res.norm() < 1e-10 * p.model.strength.f_c90) return s[a];
    const Eigen::Matrix<double, 5, 1> dx = J.partialPivLu().solve(-res);
    wood::Vector6d g = strain_to_voigt(eps);
    row = 0;
    for (int I = 0; I < 6; ++I)
      if (I != a) g[I] += dx[row++];
    eps = strain_from_voigt(g);
    eps[i][i] = eps_aa;
  }
  ADD_FAILURE() << "uniaxial point driver did not converge";
  return 0;
}

}  // namespace

// Load-unload-reload along each axis at one point: loading past yield to 3 x the yield strain,
// unloading to zero stress returns along the intact modulus E (no stiffness loss), leaving the
// permanent strain eps - sigma / E = -alpha; reloading stays elastic at E up to the yield stress
// reached before (the plateau), and crushing never damages. Tolerance 1e-9: the point driver
// solves sigma = 0 to 1e-10 f_c90, and the law is piecewise linear.
TEST(Compression, LoadUnloadCycleUnloadsAtTheIntactModulusAndKeepsThePermanentStrain) {
  for (int a = 0; a < 3; ++a) {
    const Point p = point(Eigen::Matrix3d::Identity());
    const double E = modulus(a);
    const CompressionHardening k = p.model.compression[static_cast<std::size_t>(a)];
    const double ey = k.yield / E;
    PointHistory committed = p.committed, trial;
    dealii::SymmetricTensor<2, 3> eps;
    // Loading in 12 increments to -3 ey, committing each.
    double sigma_peak = 0, eps_peak = 0;
    for (int n = 1; n <= 12; ++n) {
      eps_peak = -3 * ey * n / 12;
      sigma_peak = uniaxial_point(p, a, eps_peak, committed, trial, eps);
      committed = trial;
    }
    const double alpha = -committed.plastic_strain[static_cast<std::size_t>(a)];
    EXPECT_NEAR(sigma_peak, -k.stress(alpha), 1e-9 * k.yield) << "LRT"[a];
    // Permanent strain = total - sigma / E.
    EXPECT_NEAR(-alpha, eps_peak - sigma_peak / E, 1e-9 * ey) << "LRT"[a];
    EXPECT_GT(alpha, 1.5 * ey);
    // Unloading: the stress follows E from the peak, back to zero at the permanent strain.
    for (int n = 1; n <= 6; ++n) {
      const double e = eps_peak + (-alpha - eps_peak) * n / 6;
      const double s = uniaxial_point(p, a, e, committed, trial, eps);
      EXPECT_NEAR(s, sigma_peak + E * (e - eps_peak), 1e-9 * k.yield) << "LRT"[a] << ' ' << n;
      EXPECT_EQ(trial.plastic_strain, committed.plastic_strain) << "unloading is elastic";
      EXPECT_FALSE(trial.damaged());
      committed = trial;
    }
    EXPECT_NEAR(uniaxial_point(p, a, -alpha, committed, trial, eps), 0.0, 1e-9 * k.yield);
    // Reloading: elastic at E until the previous yield stress, then on the plateau again.
    const double s_back = uniaxial_point(p, a, eps_peak, committed, trial, eps);
    EXPECT_NEAR(s_back, sigma_peak, 1e-9 * k.yield) << "LRT"[a];
    EXPECT_NEAR(-trial.plastic_strain[static_cast<std::size_t>(a)], alpha, 1e-12) << "LRT"[a];
  }
}

// The return mapping's tangent C_ep against central differences of the stress update, at states
// with one, two and three axes yielding (one of them on the densification branch), grain
// oblique to the world axes. Central differences with step t have error O(t^2) ~ 1e-10 relative
// here, and the update is piecewise linear in the strain away from the kinks, so agreement to
// 1e-6 of |C0| shows the tangent is the derivative; the elastic stiffness C0 differs from it by
// O(1) on the yielding axes, which the test also checks.
TEST(Compression, ConsistentTangentMatchesCentralDifferencesOfTheStressUpdate) {
  const Eigen::Matrix3d frame =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Point p = point(frame);
  const dealii::Tensor<2, 3> Q = p.committed.Q;
  const auto to_world = [&](const dealii::SymmetricTensor<2, 3>& t) {
    return dealii::symmetrize(Q * static_cast<dealii::Tensor<2, 3>>(t) * transpose(Q));
  };
  const auto& f = spruce().strength;
  const auto& e = spruce().elastic;
  const double alpha_D = p.model.compression[1].densification_strain;
  struct State {
    const char* name;
    double eL, eR, eT;
    double alpha_R_committed;  // committed crushing strain along R
    int yielding_axes;         // axes whose plastic strain grows in the update
  };
  const State states[] = {
      {"L", -3 * f.f_c0 / e.E_L, 0, 0, 0, 1},
      {"L+R", -3 * f.f_c0 / e.E_L, -3 * f.f_c90 / e.E_R, 0, 0, 2},
      {"L+R+T densifying R", -3 * f.f_c0 / e.E_L, -alpha_D - 0.02, -3 * f.f_c90 / e.E_T,
       alpha_D + 0.002, 3},
  };
  for (const State& st : states) {
    PointHistory committed = p.committed;
    committed.plastic_strain[1] = -st.alpha_R_committed;
    dealii::SymmetricTensor<2, 3> eps_mat;
    eps_mat[0][0] = st.eL;
    eps_mat[1][1] = st.eR;
    eps_mat[2][2] = st.eT;
    eps_mat[0][1] = 0.1 * f.f_vLR / e.G_LR;  // shear below its strength: no damage
    const dealii::SymmetricTensor<2, 3> eps = to_world(eps_mat);
    PointHistory trial;
    const ConstitutiveResponse r = evaluate(p.model, eps, committed, trial, 1.0);
    ASSERT_FALSE(trial.damaged()) << st.name;
    int yielding = 0;
    for (std::size_t a = 0; a < 3; ++a)
      if (trial.plastic_strain[a] < committed.plastic_strain[a]) ++yielding;
    ASSERT_EQ(yielding, st.yielding_axes) << st.name;
    if (st.alpha_R_committed > 0) {  // on the densification branch
      ASSERT_GT(-trial.plastic_strain[1], p.model.compression[1].densification_strain);
    }
    const double scale = stiffness_to_voigt(committed.C_world).norm();
    const double t = 1e-6 * eps.norm();
    double worst = 0, elastic_gap = 0;
    for (unsigned int k = 0; k < 3; ++k)
      for (unsigned int l = k; l < 3; ++l) {
        dealii::SymmetricTensor<2, 3> ep = eps, em = eps;
        ep[k][l] += t;
        em[k][l] -= t;
        PointHistory scratch;
        const auto sp = evaluate(p.model, ep, committed, scratch, 1.0).stress;
        const auto sm = evaluate(p.model, em, committed, scratch, 1.0).stress;
        // For k != l, e[k][l] += t moves eps_kl and eps_lk together: d sigma = 2 T_ijkl t.
        const dealii::SymmetricTensor<2, 3> fd = (sp - sm) / (2 * t * (k == l ? 1 : 2));
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = i; j < 3; ++j) {
            worst = std::max(worst, std::abs(fd[i][j] - r.tangent[i][j][k][l]) / scale);
            elastic_gap =
                std::max(elastic_gap, std::abs(fd[i][j] - committed.C_world[i][j][k][l]) / scale);
          }
      }
    if (root())
      std::cout << "  tangent, " << st.name << " yielding: max |C_ep - FD| / |C0| = " << worst
                << ", max |C0 - FD| / |C0| = " << elastic_gap << '\n';
    EXPECT_LT(worst, 1e-6) << st.name;
    EXPECT_GT(elastic_gap, 1e-2) << st.name;  // the point is yielding: C0 is not the tangent
  }
}
