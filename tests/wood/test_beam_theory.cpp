// The closed forms of wood/beam_theory.hpp against the integrals they state, evaluated by
// quadrature here: the mean over the loaded length of the beam's Green's function.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "wood/beam_theory.hpp"

namespace {

/// F / l^2 times the double integral of G(x, s) over [a, b]^2, by the n x n midpoint rule
/// (error O(1/n^2) of the integrand's second derivatives; G has a kink on x = s, where the rule
/// loses an order, so n = 2000 gives ~1e-7 relative).
double mean_deflection(const std::function<double(double, double)>& G, double F, double a, double b,
                       int n = 2000) {
  const double h = (b - a) / n;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) sum += G(a + (i + 0.5) * h, a + (j + 0.5) * h);
  return F * sum * h * h / ((b - a) * (b - a));
}

const wood::RectangularSection kSection{0.05, 0.05};
constexpr double kE = 10.8e9, kG = 0.659e9, kF = 100;
const double kEI = kE * kSection.second_moment();
const double kGA = wood::kRectangleShearFactor * kG * kSection.area();

TEST(BeamTheory, ThreePointDeflectionIsTheMeanOfTheGreensFunction) {
  const double L = 0.49, l = 0.1;  // a wide load, so that the l terms matter (~2 %)
  const auto G = [&](double x, double s) {
    const double lo = std::min(x, s), hi = std::max(x, s);
    return lo * (L - hi) * (L * L - lo * lo - (L - hi) * (L - hi)) / (6 * kEI * L) +
           lo * (L - hi) / (kGA * L);
  };
  const double closed = wood::timoshenko_three_point_deflection(kF, L, l, kE, kG, kSection);
  EXPECT_NEAR(closed, mean_deflection(G, kF, L / 2 - l / 2, L / 2 + l / 2), 1e-6 * closed);
  // A point load: the textbook three-point bending formula.
  EXPECT_NEAR(wood::timoshenko_three_point_deflection(kF, L, 0, kE, kG, kSection),
              kF * L * L * L / (48 * kEI) + kF * L / (4 * kGA), 1e-15 * closed);
}

TEST(BeamTheory, DistributedCantileverLoadIsTheMeanOfTheGreensFunction) {
  const double c = 0.01, a = 0.4, b = 0.5;
  const auto G = [&](double x, double s) {
    const double lo = std::min(x, s) - c, hi = std::max(x, s) - c;
    return lo * lo * (3 * hi - lo) / (6 * kEI) + lo / kGA;
  };
  const double closed = wood::timoshenko_distributed_load_deflection(kF, c, a, b, kE, kG, kSection);
  EXPECT_NEAR(closed, mean_deflection(G, kF, a, b), 1e-6 * closed);
}

}  // namespace
