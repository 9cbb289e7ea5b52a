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
//  - orthotropic plasticity in compression with continuum damage in tension and shear
//    (model.damage == true). Wood crushes and it cracks, and the two leave different traces:
//    a crushed specimen unloads at its intact modulus and keeps a permanent set (kink bands along
//    the grain, collapsed cell walls across it), a cracked one loses stiffness and returns to the
//    origin. Gharib et al. (2017), "Three-dimensional constitutive modelling of arbitrarily
//    orientated timber based on continuum damage mechanics", Finite Elem. Anal. Des. 135, treat
//    compression as damage too; here compression is plasticity, as in the elasto-plastic wood
//    laws of Oudjene & Khelifa (2009, Constr. Build. Mater. 23:3359, compression with
//    densification hardening) and Schmidt & Kaliske (2009, Eng. Struct. 31:571, plasticity for
//    compression, damage for tension), and the cellular-solid picture of Gibson & Ashby
//    (Cellular Solids, 2nd ed. 1997, ch. 10: a plateau after the yield of the cell walls, then
//    densification). The update is an operator split: the plastic return mapping in the
//    effective (undamaged) stress space first, then damage on the elastic strain, the
//    strain-based coupling of Simo & Ju (1987, IJSS 23:821) and Ju (1989, IJSS 25:803).
//    A. Compression plasticity, one yield surface per material axis a = L, R, T (a multisurface
//       model, Simo & Hughes 1998, Computational Inelasticity, sec. 5.2, with Koiter's
//       associative flow rule):
//         phi_a = -s~_a - k_a(alpha_a) <= 0,   d eps_p = -sum_a dgamma_a e_a (x) e_a,
//       s~ = C0 (eps - eps_p) the effective stress in the material frame, alpha_a = -eps_p,a >= 0
//       the crushing strain of axis a. Only the normal compressive stress of its own axis
//       yields an axis; tension and shear stay elastic up to their damage. This is the Hill
//       surface restricted to compression with its shear and cross terms dropped (Hill 1948),
//       chosen because the handbook tabulates only the three uniaxial compressive strengths.
//       Hardening k_a = f_a + H_p,a alpha + H_d,a <alpha - alpha_D,a> (CompressionHardening):
//         L: f_c0, plateau (kink bands; no softening: no test here says how much), no
//            densification in the small-strain range;
//         R, T: f_c90 (proportional limit), plateau to the densification strain
//            alpha_D = 1 - 1.4 rho / rho_s (Gibson & Ashby ch. 5, the densification strain of
//            cellular solids, as recalled and discussed by Li, Magkiriadis & Harrigan 2006, J.
//            Cell. Plast. 42:371; not checked against the book), rho_s = 1500 kg/m^3 the
//            cell-wall density (Gibson & Ashby ch. 10, as recalled), then a steep hardening
//            H_d = E of that axis [assumption]. No scene here reaches alpha_D (~50 %, far outside
//            small strain); both set only the far end of the law.
//         The plateaus rise with H_p = k_plateau_slope E of the axis, 1e-3: a flat plateau makes
//         the problem ill-posed wherever a whole section is compressed uniformly (a compression
//         specimen: every section yields at once, which one takes the flow is undetermined, the
//         tangent is singular, and Newton wanders between active sets at any step size). The
//         slope makes the path unique; it raises the stress by H_p alpha, 0.1 % of f_c0 at a
//         crushing strain alpha = f_c0 / E_L (a numerical choice, not a measured hardening).
//       Return mapping (closest point, backward Euler): with the trial s_tr = C0 (eps -
//       eps_p,n), the active set A solves (C0_AA + diag k'_A) dgamma_A = -s_tr,A - k_A by a
//       local Newton iteration (exact in one step on a linear branch of k), and A is updated
//       until every dgamma >= 0 and every phi <= 0. Consistent tangent (Simo & Hughes eq.
//       5.2.25, per-axis form): C_ep = C0 - C0 P_A (C0_AA + diag k'_A)^-1 P_A^T C0,
//       symmetric, so CG + AMG still applies.
//    B. Damage in tension and shear on the elastic strain eps_e = eps - eps_p:
//    1. Effective stress s~ = M(d)^-1 sigma (MLT 1995; M = diag(1 - d) per Voigt slot, see 6), in
//       the material frame (L, R, T), solved with d by a local fixed point. Departure from the
//       common s~ = C0 eps: that one grows transverse effective stresses through the Poisson
//       coupling while the fibres soften, and initiates spurious matrix damage.
//    2. Mode indices F_m(s~), from wood::failure_indices (Hashin 1980): fibre tension ft and
//       matrix tension mt as there; matrix shear ms on the compression side (s~_R + s~_T < 0):
//       Hashin's matrix-compression index without its normal-stress terms, which A now
//       carries: F_ms = q_RT + a (wood/failure_criterion.hpp for q_RT and a).
//    3. Equivalent stretch of each mode r_m = sqrt(max(F_m, 0)) (= eps / eps_0 in the uniaxial
//       case, eps_0 = f / E), threshold kappa_m = max over the history of r_m (irreversible).
//    4. Uniaxial law per mode in terms of kappa, g = sigma / f, with the crack band model
//       (Bazant & Oh 1983, Materiaux et Constructions 16:155-177): the energy per unit volume
//       after the peak is G / h, h = the cell's width along the mode's crack normal
//       (PointHistory::width), linear softening: g = (r_f - r) / (r_f - 1) for 1 <= r <= r_f,
//       r_f = eps_f / eps_0 = 2 G E / (f^2 h): with damage, unloading returns to the origin, so
//       the energy dissipated to complete failure is the whole area under the curve,
//       f eps_f / 2, set equal to G / h. G = G_f0, E = E_L, f = f_t0 and h = width along L for
//       ft; G_f90, E_R or E_T, f_t90 and h = width along R or T (the dominant transverse stress
//       at initiation) for mt and ms (the matrix constants, as mt uses for its shear terms).
//       Damage from the secant: d = 1 - g(kappa) / kappa (so sigma = (1 - d) E eps in 1D).
//    5. Viscous regularisation of Duvaut-Lions type (Lapczyk & Hurtado 2007, Composites A 38,
//       eq. 22; Abaqus "viscous regularization"): d_v = (dt d + eta d_v,old) / (dt + eta).
//    6. Stiffness degradation of Matzenmiller, Lubliner & Taylor (1995, Mech. Mater. 20:125-152):
//       the damaged compliance divides the diagonal entries by (1 - d): S_LL by (1 - d_f),
//       S_RR, S_TT by (1 - d_m), S_RT,RT by (1 - d_q), S_LT,LT, S_LR,LR by (1 - d_s),
//       off-diagonals kept; C(d) = S(d)^-1. d_f = d_ft if s~_L >= 0 else 0 and d_m = d_mt if
//       s~_R + s~_T >= 0 else 0 (cracks close in compression), d_q = 1 - (1-d_mt)(1-d_ms),
//       d_s = 1 - (1-d_ft)(1-d_mt)(1-d_ms).
//    Tangent at an undamaged point: C_ep of A (exact). At a damaged point: SECANT by default,
//    C(d) at the current iterate's damage (the plastic flow of a point both damaged and crushed
//    is then left out of the tangent); with DamageModel::consistent_tangent the algorithmic
//    tangent d sigma / d eps of the whole update, by forward differences (Miehe 1996; see
//    evaluate()).
//    7. IMPL-EX (DamageModel::implex; Oliver, Huespe & Cante 2008, "An implicit/explicit
//       integration scheme to increase computability of non-linear material and contact/friction
//       problems", CMAME 197:1865, sec. 3): the stress of step n+1 uses thresholds extrapolated
//       from the two last converged steps, kappa~_m = kappa_m,n + dt_n+1 (kappa_m,n -
//       kappa_m,n-1) / dt_n, and the damage d~ = d(kappa~) of 4-5; the thresholds are then
//       updated implicitly from the converged strain (2-3 on the effective stress of d~), and
//       those are what the next step extrapolates from. The matrix crack-closure side of 6 is
//       explicit too: the step's stress takes it from the last converged step
//       (PointHistory::matrix_open) and records the one its own stress has for the next. Taken
//       from the iterate, it makes the stress jump where sigma_R + sigma_T changes sign with
//       sigma_R = -sigma_T != 0 (d_m divides both S_RR and S_TT), and Newton cycles at a fixed
//       residual wherever a damaged point sits there (measured on the ASTM D143 shear block).
//       The fibre side stays the iterate's: across it only S_LL changes, which multiplies
//       sigma_L = 0 there, so the stress is continuous. Within a step the stress is then
//       piecewise linear and continuous in the elastic strain (up to compression plasticity),
//       and the tangent C(d~) is exact on each piece, symmetric and positive definite: Newton
//       cannot fail on the softening, whatever the structure does (a snap-back under displacement
//       control is passed as the drop a testing machine sees). The price is a lag of the damage by
//       one step: first-order in the step size, bounded by the load step control, which limits the
//       implicit damage increment of any point per step (ProblemSettings::implex_damage_step).
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <array>

#include "wood/crack_band.hpp"
#include "wood/material.hpp"

namespace fem_reference {

/// The three damage modes, in the order of the damage arrays (compression is plastic).
enum Mode : int { fibre_tension = 0, matrix_tension = 1, matrix_shear = 2 };
inline constexpr int n_modes = 3;
inline constexpr const char* mode_names[n_modes] = {"d_ft", "d_mt", "d_ms"};
/// Plastic strain per material axis in the ParaView output.
inline constexpr const char* plastic_strain_names[3] = {"eps_p_L", "eps_p_R", "eps_p_T"};

/// Slope of the compression plateaus as a fraction of the axis modulus (A: it keeps a uniformly
/// compressed section well posed).
inline constexpr double k_plateau_slope = 1e-3;

/// Yield stress in compression of one material axis as a function of its crushing strain alpha
/// = -eps_p >= 0 (constitutive.hpp, A): k(alpha) = f + H_p alpha + H_d <alpha - alpha_D>.
struct CompressionHardening {
  double yield = 0;                  ///< f, compressive strength magnitude [Pa]
  double plateau_modulus = 0;        ///< H_p [Pa]
  double densification_strain = 1;   ///< alpha_D [-]
  double densification_modulus = 0;  ///< H_d [Pa]
  double stress(double alpha) const {
    return yield + plateau_modulus * alpha +
           (alpha > densification_strain ? densification_modulus * (alpha - densification_strain)
                                         : 0.0);
  }
  /// dk/dalpha; at the kink alpha = alpha_D the plateau slope (left derivative).
  double slope(double alpha) const {
    return plateau_modulus + (alpha > densification_strain ? densification_modulus : 0.0);
  }
};

/// The compression laws of the three axes L, R, T from the strengths, elasticity and density
/// (constants and sources in constitutive.hpp, A): L a plateau at f_c0; R and T the plateau at
/// f_c90 to alpha_D = 1 - 1.4 rho / rho_s, then H_d = E_R or E_T.
std::array<CompressionHardening, 3> compression_laws(const wood::Material& material);

/// Constants of the damage model shared by every point.
struct DamageModel {
  bool damage = false;                         ///< false: linear elasticity
  wood::Strengths strength;                    ///< [Pa]
  wood::FractureEnergies energy;               ///< [J/m^2]
  wood::Matrix6d S0 = wood::Matrix6d::Zero();  ///< undamaged compliance, material frame
  wood::Matrix6d C0 = wood::Matrix6d::Zero();  ///< undamaged stiffness, material frame
  double E_L = 0, E_R = 0, E_T = 0;
  /// Compression plasticity of the axes L, R, T (compression_laws).
  std::array<CompressionHardening, 3> compression{};
  /// Duvaut-Lions viscosity eta [s of pseudo time], scene fem.viscosity_s.
  double viscosity_s = 0;
  /// Cap on damage, so that C(d) = S(d)^-1 stays finite: the residual stiffness 1e-6 of the
  /// intact one carries a stress of < 1e-6 r_f f at the end of softening.
  double d_max = 1.0 - 1e-6;
  /// Newton tangent at damaged points: false = secant C(d) (symmetric, positive definite, linear
  /// convergence), true = consistent (quadratic convergence, non-symmetric, indefinite).
  bool consistent_tangent = false;
  /// Integration of the damage (scene fem.damage_integration): false = implicit (backward Euler,
  /// B1-5), true = IMPL-EX (item 7).
  bool implex = false;
};

/// The crack band law of item 4 (wood/crack_band.hpp), shared with pbdwood's fracture.
using wood::crack_band_ratio;
using wood::damage_of_kappa;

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
  std::array<double, n_modes> kappa{{0, 0, 0}};  ///< max equivalent stretch per mode [-]
  std::array<double, n_modes> d{{0, 0, 0}};      ///< damage per mode (after viscous regularisation)
  /// Plastic (crushing) strain along L, R, T, material frame, <= 0 [-].
  std::array<double, 3> plastic_strain{{0, 0, 0}};
  /// Material axis of the matrix modes (1 = R, 2 = T), fixed at initiation from the dominant
  /// transverse stress; it selects their modulus (E_R or E_T) and their crack band width (width
  /// along R or T). 0 until then.
  int matrix_axis = 0;
  /// Mode with the largest index >= 1 at the last evaluation, -1 = none.
  int failed_mode = -1;
  /// IMPL-EX (item 7): rate of each threshold over the step that produced this history,
  /// (kappa_n - kappa_n-1) / dt_n [1/s of pseudo time]; 0 with the implicit integration.
  std::array<double, n_modes> kappa_rate{{0, 0, 0}};
  /// IMPL-EX (item 7): the matrix crack-closure side of item 6 at the end of the step that
  /// produced this history, from its stress: open while sigma_R + sigma_T >= 0. The next step's
  /// stress uses it, not its own.
  bool matrix_open = true;
  /// The stress of the last evaluation was computed with some damage > 0 (with IMPL-EX, d~ may
  /// be positive where the implicit d is still 0): the tangent is then not the elastic one.
  bool degraded = false;
  bool damaged() const { return d[0] > 0 || d[1] > 0 || d[2] > 0; }
  bool crushed() const {
    return plastic_strain[0] < 0 || plastic_strain[1] < 0 || plastic_strain[2] < 0;
  }
};

struct ConstitutiveResponse {
  dealii::SymmetricTensor<2, 3> stress;  ///< world frame [Pa]
  /// Secant or consistent stiffness (DamageModel::consistent_tangent), world frame [Pa]. Only
  /// minor symmetries are assumed: the consistent tangent lacks the major one.
  dealii::SymmetricTensor<4, 3> tangent;
  /// Elastic (recoverable) energy density 1/2 sigma : (eps - eps_p) [J/m^3].
  double stored_energy = 0;
};

/// Plastic return mapping of A alone (constitutive.hpp), material frame, Voigt [L, R, T, RT, LT,
/// LR] with engineering shear: the effective stress s~ = C0 (gamma - eps_p), the updated plastic
/// strain and the consistent tangent C_ep (6x6). `plastic_strain` holds eps_p,n on entry and
/// eps_p,n+1 on return.
struct PlasticUpdate {
  wood::Vector6d stress;
  wood::Matrix6d tangent;
  bool yielding = false;  ///< some axis is active
};
PlasticUpdate compression_return_mapping(const DamageModel& model, const wood::Vector6d& gamma,
                                         std::array<double, 3>& plastic_strain);

/// dt: pseudo-time increment of the load step (viscous regularisation). need_tangent = false
/// skips the finite differences of the consistent tangent (residual-only evaluations; the
/// returned tangent is then the secant one).
ConstitutiveResponse evaluate(const DamageModel& model, const dealii::SymmetricTensor<2, 3>& strain,
                              const PointHistory& committed, PointHistory& trial, double dt,
                              bool need_tangent = true);

}  // namespace fem_reference
