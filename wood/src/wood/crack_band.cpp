#include "wood/crack_band.hpp"

#include <algorithm>

namespace wood {

double crack_band_ratio(const double G, const double E, const double f, const double h) {
  // eps_f = 2 G / (f h), eps_0 = f / E.
  return 2 * G * E / (f * f * h);
}

double damage_of_kappa(const double kappa, const double ratio) {
  if (kappa <= 1) return 0;
  const double g = kappa >= ratio ? 0.0 : (ratio - kappa) / (ratio - 1);
  return 1 - g / kappa;
}

double dissipated_energy_of_kappa(const double kappa, const double ratio) {
  if (kappa <= 1) return 0;
  const double k = std::min(kappa, ratio);
  const double g = (ratio - k) / (ratio - 1);
  // 1/2 (elastic branch) + the softening branch's area from 1 to k, less the secant's 1/2 g k.
  const double softening =
      ((ratio - 1) * (ratio - 1) - (ratio - k) * (ratio - k)) / (2 * (ratio - 1));
  return 0.5 + softening - 0.5 * g * k;
}

}  // namespace wood
