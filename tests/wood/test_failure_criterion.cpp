// The shared failure criterion (wood/failure_criterion.hpp): Hashin-type mode indices.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "wood/failure_criterion.hpp"

namespace {

wood::Strengths strengths() {
  // Arbitrary distinct positive values [Pa], so that a swapped strength shows.
  return {60e6, 40e6, 2.5e6, 4e6, 7e6, 6e6, 1.5e6};
}

wood::Vector6d voigt(double L, double R, double T, double RT, double LT, double LR) {
  wood::Vector6d v;
  v << L, R, T, RT, LT, LR;
  return v;
}

}  // namespace

// Each mode's index is exactly 1 under the uniaxial stress at its strength, quadratic below it
// (1/4 at half the strength), and the other sign's mode is 0.
TEST(FailureCriterion, UniaxialStressAtEachStrengthGivesIndexOne) {
  const wood::Strengths f = strengths();
  const double tol = 1e-14;
  auto r = wood::failure_indices(voigt(f.f_t0, 0, 0, 0, 0, 0), f);
  EXPECT_NEAR(r.fibre_tension, 1.0, tol);
  EXPECT_EQ(r.fibre_compression, 0.0);
  r = wood::failure_indices(voigt(0.5 * f.f_t0, 0, 0, 0, 0, 0), f);
  EXPECT_NEAR(r.fibre_tension, 0.25, tol);
  r = wood::failure_indices(voigt(-f.f_c0, 0, 0, 0, 0, 0), f);
  EXPECT_NEAR(r.fibre_compression, 1.0, tol);
  EXPECT_EQ(r.fibre_tension, 0.0);
  for (int axis : {wood::vR, wood::vT}) {
    wood::Vector6d s = wood::Vector6d::Zero();
    s[axis] = f.f_t90;
    r = wood::failure_indices(s, f);
    EXPECT_NEAR(r.matrix_tension, 1.0, tol) << axis;
    EXPECT_EQ(r.matrix_compression, 0.0);
    s[axis] = -f.f_c90;
    r = wood::failure_indices(s, f);
    EXPECT_NEAR(r.matrix_compression, 1.0, tol) << axis;
    EXPECT_EQ(r.matrix_tension, 0.0);
  }
}

// Shear at its strength fails the tension modes it enters (sigma_L = 0 and s = 0 count as the
// tension side), and combines quadratically with the normal stress.
TEST(FailureCriterion, ShearInteraction) {
  const wood::Strengths f = strengths();
  const double tol = 1e-14;
  auto r = wood::failure_indices(voigt(0, 0, 0, 0, 0, f.f_vLR), f);
  EXPECT_NEAR(r.fibre_tension, 1.0, tol);
  EXPECT_NEAR(r.matrix_tension, 1.0, tol);
  r = wood::failure_indices(voigt(0, 0, 0, 0, f.f_vLT, 0), f);
  EXPECT_NEAR(r.fibre_tension, 1.0, tol);
  r = wood::failure_indices(voigt(0, 0, 0, f.f_vRT, 0, 0), f);
  EXPECT_NEAR(r.matrix_tension, 1.0, tol);
  EXPECT_NEAR(r.fibre_tension, 0.0, tol);  // rolling shear does not enter the fibre mode
  // 0.8^2 + 0.6^2 = 1.
  r = wood::failure_indices(voigt(0.8 * f.f_t0, 0, 0, 0, 0.6 * f.f_vLT, 0), f);
  EXPECT_NEAR(r.fibre_tension, 1.0, tol);
  r = wood::failure_indices(voigt(0, 0.6 * f.f_t90, 0, 0, 0, 0.8 * f.f_vLR), f);
  EXPECT_NEAR(r.matrix_tension, 1.0, tol);
  // Fibre compression ignores shear (Hashin eq. 24): kinking is not modelled.
  r = wood::failure_indices(voigt(-0.5 * f.f_c0, 0, 0, 0, f.f_vLT, 0), f);
  EXPECT_NEAR(r.fibre_compression, 0.25, tol);
}

// The matrix indices depend on the transverse stress only through its invariants
// sigma_R + sigma_T and tau_RT^2 - sigma_R sigma_T, so rotating the R-T stress state about L
// leaves them unchanged.
TEST(FailureCriterion, MatrixModesAreInvariantUnderRotationAboutTheGrain) {
  const wood::Strengths f = strengths();
  for (const double sign : {1.0, -1.0}) {
    const double sR = sign * 1.2e6, sT = sign * 0.4e6, tRT = 0.5e6;
    const auto r0 = wood::failure_indices(voigt(1e6, sR, sT, tRT, 0, 0), f);
    for (const double deg : {17.0, 45.0, 71.0}) {
      const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
      // 2D tensor rotation of [[sR, tRT], [tRT, sT]].
      const double R = c * c * sR + s * s * sT + 2 * s * c * tRT;
      const double T = s * s * sR + c * c * sT - 2 * s * c * tRT;
      const double RT = (c * c - s * s) * tRT + s * c * (sT - sR);
      const auto r = wood::failure_indices(voigt(1e6, R, T, RT, 0, 0), f);
      EXPECT_NEAR(r.matrix_tension, r0.matrix_tension, 1e-12) << deg;
      EXPECT_NEAR(r.matrix_compression, r0.matrix_compression, 1e-12) << deg;
    }
    // Active mode (its index may be negative far below failure, see the header).
    EXPECT_NE(sign > 0 ? r0.matrix_tension : r0.matrix_compression, 0.0);
  }
}

TEST(FailureCriterion, RefusesNonPositiveStrengths) {
  wood::Strengths f = strengths();
  f.f_vRT = 0;
  EXPECT_THROW(wood::failure_indices(wood::Vector6d::Zero(), f), std::invalid_argument);
}
