// The crack band law both methods soften with (wood/crack_band.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "wood/crack_band.hpp"

namespace {

/// sigma / f on the law's envelope at stretch r (monotonic loading): r up to 1, then g(r).
double envelope(double r, double ratio) {
  return r <= 1 ? r : (1 - wood::damage_of_kappa(r, ratio)) * r;
}

}  // namespace

TEST(CrackBand, TheUltimateStretchMakesTheAreaUnderTheLawTheFractureEnergyPerBandWidth) {
  // Spruce-like constants: G_f90 = 300 J/m^2, E_R = 0.9 GPa, f_t90 = 2.5 MPa, h = 1 cm.
  const double G = 300, E = 0.9e9, f = 2.5e6, h = 0.01;
  const double ratio = wood::crack_band_ratio(G, E, f, h);
  const double eps_0 = f / E;
  // The triangle under the law, f eps_f / 2, is G / h.
  EXPECT_NEAR(0.5 * f * ratio * eps_0, G / h, 1e-9 * G / h);
}

TEST(CrackBand, DamageFollowsTheLinearSofteningAndUnloadsThroughTheOrigin) {
  const double ratio = 8;
  EXPECT_EQ(wood::damage_of_kappa(0.5, ratio), 0);
  EXPECT_EQ(wood::damage_of_kappa(1, ratio), 0);
  // Halfway down the softening branch the stress is half the strength.
  EXPECT_NEAR(envelope(0.5 * (1 + ratio), ratio), 0.5, 1e-15);
  EXPECT_NEAR(envelope(ratio, ratio), 0, 1e-15);
  EXPECT_EQ(wood::damage_of_kappa(2 * ratio, ratio), 1);
}

TEST(CrackBand, DissipatedEnergyIsTheAreaUnderTheLawLessWhatTheSecantReturns) {
  // Midpoint-rule integral of the envelope up to kappa, less 1/2 sigma(kappa) kappa: an
  // independent evaluation, exact to O(dr^2) on the law's two linear branches.
  const double ratio = 6;
  for (double kappa : {0.7, 1.0, 1.5, 3.0, 5.9, 6.0, 9.0}) {
    const int n = 200000;
    const double dr = kappa / n;
    double area = 0;
    for (int k = 0; k < n; ++k) area += envelope((k + 0.5) * dr, ratio) * dr;
    const double expected = area - 0.5 * envelope(kappa, ratio) * kappa;
    EXPECT_NEAR(wood::dissipated_energy_of_kappa(kappa, ratio), expected, 1e-8) << kappa;
  }
  // Complete failure dissipates the whole triangle, r_f / 2 in units of f eps_0.
  EXPECT_NEAR(wood::dissipated_energy_of_kappa(ratio, ratio), 0.5 * ratio, 1e-15);
}
