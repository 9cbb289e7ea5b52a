#pragma once
// The constitutive law at one quadrature point, kept apart from assembly.
//
// Contract: response = evaluate(model, strain, committed, trial, dt)
// takes the total small strain at the end of the current load step and the history committed at
// the end of the previous step, writes the trial history (damage variables, thresholds) to
// `trial`, and returns the stress and the tangent used by Newton. The solver copies trial to
// committed only once a load step has converged, so a failed step can be cut back and retried.
//
// Two laws:
//  - linear orthotropic elasticity (model.damage == false): sigma = C0 : eps;
//  - orthotropic continuum damage (model.damage == true), in the spirit of Gharib et al. (2017),
//    "Three-dimensional constitutive modelling of arbitrarily orientated timber based on
//    continuum damage mechanics", Finite Elem. Anal. Des. 135. The paper's text was not
//    available here; the model is built from the standard pieces it combines, each cited below:
//    1. Effective stress s~ = M(d)^-1 sigma (MLT 1995; M = diag(1 - d) per Voigt slot, see 6), in
//       the material frame (L, R, T), solved with d by a local fixed point. Departure from the
//       common s~ = C0 eps: that one grows transverse effective stresses through the Poisson
//       coupling while the fibres soften, and initiates spurious matrix damage.
//    2. Mode indices F_m(s~) of wood::failure_indices (Hashin 1980, 4 modes: fibre tension ft,
//       fibre compression fc, matrix tension mt, matrix compression mc), written once in the
//       shared material component.
//    3. Equivalent stretch of each mode r_m = sqrt(max(F_m, 0)) (= eps / eps_0 in the uniaxial
//       case, eps_0 = f / E), threshold kappa_m = max over the history of r_m (irreversible).
//    4. Uniaxial law per mode in terms of kappa, g = sigma / f, with the crack band model
//       (Bazant & Oh 1983, Materiaux et Constructions 16:155-177): the energy per unit volume
//       after the peak is G / h, h = the cell's width along the mode's crack normal
//       (PointHistory::width):
//         tension (ft, mt), linear softening: g = (r_f - r) / (r_f - 1) for 1 <= r <= r_f,
//            r_f = eps_f / eps_0 = 2 G E / (f^2 h): with damage, unloading returns to the
//            origin, so the energy dissipated to complete failure is the whole area under the
//            curve, f eps_f / 2, set equal to G / h.
//         compression (fc, mc), plateau then linear softening: g = 1 for 1 <= r <= r_p,
//            g = (r_s - r) / (r_s - r_p) for r_p < r <= r_s, r_s = r_p + 2 G E / (f^2 h):
//            the softening branch alone spans the crack-band strain 2 G / (f h); the plateau
//            (crushing, r_p = plateau_ratio) dissipates f eps_0 (r_p - 1) per volume on top.
//         G = G_f0 for the fibre modes, G_f90 for the matrix modes (assumption for compression:
//         wood::FractureEnergies has no crushing energy). E = E_L and h = width along L for the
//         fibre modes; E_R or E_T and h = width along R or T (the dominant transverse stress at
//         initiation) for the matrix modes.
//       Damage from the secant: d = 1 - g(kappa) / kappa (so sigma = (1 - d) E eps in 1D).
//    5. Viscous regularisation of Duvaut-Lions type (Lapczyk & Hurtado 2007, Composites A 38,
//       eq. 22; Abaqus "viscous regularization"): d_v = (dt d + eta d_v,old) / (dt + eta).
//    6. Stiffness degradation of Matzenmiller, Lubliner & Taylor (1995, Mech. Mater. 20:125-152):
//       the damaged compliance divides the diagonal entries by (1 - d): S_LL by (1 - d_f),
//       S_RR, S_TT, S_RT,RT by (1 - d_m), S_LT,LT, S_LR,LR by (1 - d_s), off-diagonals kept;
//       C(d) = S(d)^-1. d_f = d_ft if s~_L >= 0 else d_fc (crack closure in compression),
//       d_m = d_mt if s~_R + s~_T >= 0 else d_mc, d_s = 1 - (1-d_ft)(1-d_fc)(1-d_mt)(1-d_mc).
//    Tangent: SECANT by default, C(d) at the current iterate's damage; with
//    DamageModel::consistent_tangent the algorithmic tangent d sigma / d eps of the update, by
//    forward differences at the damaged points (Miehe 1996; see evaluate()).
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <array>

#include "wood/material.hpp"

namespace fem_reference {

/// The four failure modes, in the order of the damage arrays.
enum Mode : int {
  fibre_tension = 0,
  fibre_compression = 1,
  matrix_tension = 2,
  matrix_compression = 3
};
inline constexpr const char* mode_names[4] = {"d_ft", "d_fc", "d_mt", "d_mc"};

/// Constants of the damage model shared by every point.
struct DamageModel {
  bool damage = false;                         ///< false: linear elasticity
  wood::Strengths strength;                    ///< [Pa]
  wood::FractureEnergies energy;               ///< [J/m^2]
  wood::Matrix6d S0 = wood::Matrix6d::Zero();  ///< undamaged compliance, material frame
  wood::Matrix6d C0 = wood::Matrix6d::Zero();  ///< undamaged stiffness, material frame
  double E_L = 0, E_R = 0, E_T = 0;
  /// End of the compression plateau as a multiple of the strain at the strength. Assumption (no
  /// value available from the paper here): 4, i.e. crushing strains of ~1.5 % along the grain for
  /// spruce (f_c0/E_L ~ 0.4 %), the order of the plateaus in clear-wood compression tests.
  double plateau_ratio = 4.0;
  /// Duvaut-Lions viscosity eta [s of pseudo time], scene fem.viscosity_s.
  double viscosity_s = 0;
  /// Cap on damage, so that C(d) = S(d)^-1 stays finite: the residual stiffness 1e-6 of the
  /// intact one carries a stress of < 1e-6 r_f f at the end of softening.
  double d_max = 1.0 - 1e-6;
  /// Newton tangent at damaged points: false = secant C(d) (symmetric, positive definite, linear
  /// convergence), true = consistent (quadratic convergence, non-symmetric, indefinite).
  bool consistent_tangent = false;
};

/// Ultimate stretch ratio r_f (tension) or softening length r_s - r_p (compression) of the crack
/// band law: 2 G E / (f^2 h). Tension needs r_f > 1 (no snap-back of the local law): h < 2 G E /
/// f^2.
double crack_band_ratio(double G, double E, double f, double h);

/// What is stored at each quadrature point (in CellDataStorage, as in deal.II step-44).
struct PointHistory {
  /// Undamaged stiffness in world components, rotated once from the material frame [Pa].
  dealii::SymmetricTensor<4, 3> C_world;
  /// Material frame at the point: columns L, R, T in world components (world = Q material).
  dealii::Tensor<2, 3> Q;
  /// Stress at the end of the last converged load step, world frame [Pa].
  dealii::SymmetricTensor<2, 3> stress;
  /// Width of the cell along the material axes L, R, T [m]: the spread of n . x over the cell's
  /// vertices for n = L, R, T. The crack band width of a mode is the width along its crack normal
  /// (Oliver 1989, IJNME 28:461, the element's projection on the crack normal; Govindjee, Kay &
  /// Simo 1995, IJNME 38:3611): L for the fibre modes, and R or T (the dominant transverse
  /// stress at initiation) for the matrix modes. Volume^(1/3) would be the width only for cubes:
  /// in a slice one cell thick it counts the thickness into the band.
  std::array<double, 3> width{{0, 0, 0}};

  /// false: the point stays linear elastic whatever its stress (scene fem.elastic_regions).
  bool damageable = true;
  std::array<double, 4> kappa{{0, 0, 0, 0}};  ///< max equivalent stretch per mode [-]
  std::array<double, 4> d{{0, 0, 0, 0}};      ///< damage per mode (after viscous regularisation)
  /// Material axis of the matrix modes (1 = R, 2 = T), fixed at initiation from the dominant
  /// transverse stress; it selects their modulus (E_R or E_T) and their crack band width (width
  /// along R or T). 0 until then.
  int matrix_axis = 0;
  /// Mode with the largest index >= 1 at the last evaluation, -1 = none.
  int failed_mode = -1;
  bool damaged() const { return d[0] > 0 || d[1] > 0 || d[2] > 0 || d[3] > 0; }
};

struct ConstitutiveResponse {
  dealii::SymmetricTensor<2, 3> stress;  ///< world frame [Pa]
  /// Secant or consistent stiffness (DamageModel::consistent_tangent), world frame [Pa]. Only
  /// minor symmetries are assumed: the consistent tangent lacks the major one.
  dealii::SymmetricTensor<4, 3> tangent;
};

/// dt: pseudo-time increment of the load step (viscous regularisation). need_tangent = false
/// skips the finite differences of the consistent tangent (residual-only evaluations; the
/// returned tangent is then the secant one).
ConstitutiveResponse evaluate(const DamageModel& model, const dealii::SymmetricTensor<2, 3>& strain,
                              const PointHistory& committed, PointHistory& trial, double dt,
                              bool need_tangent = true);

/// Damage of one mode as a function of its threshold kappa (rate-independent part), for the
/// tests: tension law if `compression` is false, plateau law otherwise.
double damage_of_kappa(double kappa, double ratio, double plateau_ratio, bool compression);

}  // namespace fem_reference
