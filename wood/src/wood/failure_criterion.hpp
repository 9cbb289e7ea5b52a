#pragma once
// The failure surface of clear wood, decomposed into fibre and matrix modes. Written once here
// because both methods test it: fem_reference's continuum damage initiates with it, and pbdwood's
// fracture will break bonds with it.
//
// The decomposition follows Hashin's 3D criterion for a unidirectional fibre composite
// (Z. Hashin, "Failure criteria for unidirectional fiber composites", J. Appl. Mech. 47 (1980)
// 329-334, eqs. 23-26), with wood's L as the fibre direction and the R-T plane as the transverse
// plane, as in the timber CDM of Gharib et al. (Finite Elements in Analysis and Design 135, 2017)
// and Sandhaas (TU Delft thesis, 2012). Departure from Hashin: the transverse plane of wood is not
// isotropic in shear, so the axial shear strength is split into f_vLR and f_vLT; the transverse
// normal strengths f_t90 and f_c90 are one value for R and T (wood::Strengths holds one each).
#include "wood/material.hpp"

namespace wood {

/// Failure indices of the four modes; >= 1 means the mode has failed. A mode whose sign
/// condition does not hold (e.g. fibre compression while sigma_L >= 0) has index 0.
struct FailureIndices {
  double fibre_tension = 0;       ///< sigma_L >= 0
  double fibre_compression = 0;   ///< sigma_L < 0
  double matrix_tension = 0;      ///< sigma_R + sigma_T >= 0
  double matrix_compression = 0;  ///< sigma_R + sigma_T < 0
};

/// Hashin-type indices of a fibre-frame stress (Voigt [L, R, T, RT, LT, LR], Pa; strengths are
/// positive magnitudes, Pa). With s = sigma_R + sigma_T, q_RT = (tau_RT^2 - sigma_R
/// sigma_T)/f_vRT^2 (the transverse shear invariant) and a = (tau_LR/f_vLR)^2 + (tau_LT/f_vLT)^2:
///   fibre tension      (sigma_L >= 0): (sigma_L/f_t0)^2 + a                      [Hashin eq. 23]
///   fibre compression  (sigma_L <  0): (sigma_L/f_c0)^2                          [eq. 24]
///   matrix tension     (s >= 0):       (s/f_t90)^2 + q_RT + a                    [eq. 25]
///   matrix compression (s <  0):       ((f_c90/(2 f_vRT))^2 - 1) s/f_c90
///                                      + s^2/(4 f_vRT^2) + q_RT + a              [eq. 26]
/// Each index is quadratic in the stress (the compression-matrix one has a linear term too, so it
/// is negative for mild transverse compression when f_c90 > 2 f_vRT, as in Hashin), and
/// equals 1 under the corresponding uniaxial stress at its strength. Requires all seven strengths
/// to be positive (std::invalid_argument otherwise).
FailureIndices failure_indices(const Vector6d& stress_fibre_frame, const Strengths& strengths);

}  // namespace wood
