#pragma once
// The default split of the orthotropic constants between rods and shape matching.
//
// Shape matching with per-axis stiffness kappa_a (per unit mass) in the rotated fibre frame has,
// for a homogeneous small strain eps (fibre frame), the energy density
//   psi = 1/2 sum_ab k_a eps_ab^2,   k_a = rho s kappa_a / m,   s = group second moment / 3
// (derivation in docs/solver.md, "Stiffness mapping"). It therefore carries a normal modulus k_a
// along each axis, with no Poisson coupling, and the shear modulus G_ab = (k_a + k_b) / 4.
// The mapping matches the two longitudinal shear moduli exactly, and the mean transverse normal
// modulus (E_R + E_T) / 2:
//   k_L = 2 (G_LR + G_LT) - (E_R + E_T) / 2,   k_R = 4 G_LR - k_L,   k_T = 4 G_LT - k_L.
// The rods carry the rest of the longitudinal modulus, E_rod = E_L - k_L, in stretch and bending
// (so the section's E_L A and E_L I are complete), and torsion with (G_LR + G_LT) / 2.
// What this leaves out, for calibration against the FE to fit: the rolling shear G_RT comes out as
// (k_R + k_T) / 4 instead of G_RT, and E_R, E_T individually only on average.
#include "pbdwood/model/model.hpp"

namespace pbdwood {

StiffnessSplit default_stiffness_split(const wood::OrthotropicElasticity& e);

/// A group's stiffness per unit mass kappa (3, fibre axes) that gives the moduli k of the split,
/// for the group of the particle of `mass` with second moment S = sum m r r^T [kg m^2]
/// (`density` turns the mass into the volume V the group stands for).
///
/// Isotropic rule, exact where S = s I (interior lattice groups): kappa_a = k_a V / s with
/// s = trace(S) / 3.
Eigen::Vector3d isotropic_group_stiffness(const Eigen::Vector3d& k, const Eigen::Matrix3d& S,
                                          double mass, double density);

/// Per-axis rule, for irregular groups whose second moment in the fibre frame, S_fibre, is not
/// isotropic. With its diagonal D (the off-diagonal terms dropped; they average out over groups
/// of random shape), a homogeneous strain has the group energy V psi with
///   normal moduli  K_aa = n_a = kappa_a D_a / V  (eps_aa alone leaves A = F S symmetric: R = I),
///   shear moduli   G_ab = f_ab (n_a + n_b) / 4,  f_ab = 4 D_a D_b / (D_a + D_b)^2 <= 1,
/// where f_ab is what the polar rotation of A = F S takes away: under eps_ab = eps_ba = e it
/// turns by theta = e (D_a - D_b) / (D_a + D_b) and the residuals become
/// 2 e D_a / (D_a + D_b) r_b and 2 e D_b / (D_a + D_b) r_a (2D algebra about the third axis).
/// For D = s I, f = 1 and the lattice's relations return. The rule keeps the split's targets:
///   G_LR and G_LT exact, and the mean transverse normal modulus (n_R + n_T) / 2 = (k_R + k_T) / 2:
///   n_L + n_R = (k_L + k_R) / f_LR,  n_L + n_T = (k_L + k_T) / f_LT,  n_R + n_T = k_R + k_T,
/// so n_L exceeds k_L by O(1 - f); the rods' E_L - k_L is not changed for it (E_L comes out
/// high by that amount, about 1 % for the groups of fill and grow). Where some n_a or D_a is not
/// positive (a group nearly flat or a line), the isotropic rule is used instead.
Eigen::Vector3d per_axis_group_stiffness(const Eigen::Vector3d& k, const Eigen::Matrix3d& S_fibre,
                                         double mass, double density);

}  // namespace pbdwood
