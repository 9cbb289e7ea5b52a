#pragma once
// The crack band law of both methods (Bazant & Oh 1983, "Crack band theory for fracture of
// concrete", Materiaux et Constructions 16:155-177): a mode softens linearly after its strength,
// over a strain set by its fracture energy G and the width h of the band that carries the crack,
// so that the energy dissipated to complete failure is G per unit crack area whatever h is.
//
// In terms of the equivalent stretch r = eps / eps_0 (eps_0 = f / E; r = sqrt(F) of the mode's
// failure index F, wood/failure_criterion.hpp) and its largest value so far, the threshold kappa:
//   sigma / f = g(kappa) = (r_f - kappa) / (r_f - 1) for 1 <= kappa <= r_f, 0 beyond,
//   r_f = eps_f / eps_0 = 2 G E / (f^2 h),
// the area f eps_f / 2 under the curve being G / h. Damage is the secant's loss,
// d = 1 - g(kappa) / kappa, so sigma = (1 - d) E eps and unloading returns to the origin.
// fem_reference integrates it at each quadrature point with h the element's width, pbdwood per
// shape-matching group with h its particle's cell width.

namespace wood {

/// Ultimate stretch ratio r_f = 2 G E / (f^2 h) [-]. The law needs r_f > 1 (no snap-back of the
/// local law): h < 2 G E / f^2.
double crack_band_ratio(double G, double E, double f, double h);

/// d(kappa) of the linear softening to kappa = ratio: 0 up to kappa = 1, 1 from kappa = ratio.
double damage_of_kappa(double kappa, double ratio);

/// The energy dissipated per unit volume once the threshold has reached kappa, in units of
/// f eps_0 (the area under the law up to kappa less the energy the secant returns): 0 up to
/// kappa = 1, r_f / 2 (that is, G / (h f eps_0)) from kappa = r_f.
double dissipated_energy_of_kappa(double kappa, double ratio);

}  // namespace wood
