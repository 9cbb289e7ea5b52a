#pragma once
// XPBD kernels of Cosserat rods (Kugelstadt and Schömer 2016, "Position and orientation based
// Cosserat rods", SCA) in compliance form (Macklin et al. 2016, "XPBD"). Each takes the degrees
// of freedom it moves, their inverse masses/inertias, the substep dt and its multiplier lambda
// (zeroed at the start of each substep) explicitly.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pbdwood/model/particles.hpp"
#include "pbdwood/model/rods.hpp"

namespace pbdwood {

/// Stretch-shear constraint of one segment, resolved in the edge frame (d1, d2, d3) = R(q):
///   C = R^T (x1 - x0) / l - e3,   E = 0.5 sum_a C_a^2 / alpha_a,
/// with alpha_3 = 1 / (l E A) (stretch) and alpha_1,2 = 1 / (l kappa G A) (shear).
/// Generalised inverse mass (isotropic edge inertia w_q): along d3 (w0 + w1) / l^2, across
/// (w0 + w1) / l^2 + w_q, since dC/dtheta = [d3]x  (K&S eq. 37 generalised to XPBD).
void project_stretch_shear(Eigen::Ref<Eigen::Vector3d> x0, Eigen::Ref<Eigen::Vector3d> x1,
                           double w0, double w1, Eigen::Quaterniond& q, double wq,
                           double rest_length, const Eigen::Vector3d& compliance, double dt,
                           Eigen::Ref<Eigen::Vector3d> lambda);

/// Bend-twist constraint between consecutive edges, in the frame of q0:
///   C = Im(conj(q0) q1) - Im(Omega0),  (the discrete Darboux vector is 2 Im(conj(q0) q1) / l)
///   E = 0.5 sum_a C_a^2 / alpha_a,  alpha_1,2 = l / (4 E I), alpha_3 = l / (4 G J),
/// taking the sign of Omega0 nearer to the current value (K&S eq. 42). dC/dtheta1 = R(q0)^T / 2.
void project_bend_twist(Eigen::Quaterniond& q0, double wq0, Eigen::Quaterniond& q1, double wq1,
                        const Eigen::Vector3d& rest_darboux, const Eigen::Vector3d& compliance,
                        double dt, Eigen::Ref<Eigen::Vector3d> lambda);

/// Number of constraints the batched rod kernels below project at once (one per SIMD lane).
inline constexpr int kRodBatch = 4;

/// Projects rods.stretch_shear[first .. last) of one colour (no shared particle or edge) once,
/// in batches of kRodBatch from `first`, one constraint per SIMD lane: each exactly as
/// project_stretch_shear does (same formulas and order; FMA contraction and rounding aside),
/// multipliers in rods.lambda_ss, edge inverse inertias from rods.edges.inv_inertia. Lanes do not
/// interact, so how a colour is cut into calls does not change any result. With first_iteration
/// the stored multipliers are taken as zero (the substep's start) and overwritten, so that the
/// solver needs no zeroing pass over them.
void project_stretch_shear_range(RodSet& rods, Particles& p, int first, int last, double dt,
                                 bool first_iteration = false);
/// The same for rods.bend_twist[first .. last) and project_bend_twist.
void project_bend_twist_range(RodSet& rods, int first, int last, double dt,
                              bool first_iteration = false);
/// The same for rods.coupling[first .. last) and project_orientation_coupling (particle inverse
/// inertias from p.inv_inertia, multipliers in rods.lambda_c).
void project_orientation_coupling_range(RodSet& rods, Particles& p, int first, int last, double dt,
                                        bool first_iteration = false);

/// Orientation coupling of a particle and a rod edge relative to their rest configuration:
///   C = -theta,  theta = rotation vector from q_e to q_p r0,  E = 0.5 |C|^2 / alpha.
void project_orientation_coupling(Eigen::Quaterniond& qp, double wp, Eigen::Quaterniond& qe,
                                  double we, const Eigen::Quaterniond& rest_relative,
                                  double compliance, double dt, Eigen::Ref<Eigen::Vector3d> lambda);

/// The corrections that a multiplier increment implies, Delta x = M^-1 grad C^T dlambda, applied
/// without a solve (the second half of each projection above; also for direct solvers that
/// compute dlambda for a whole rod at once).
void apply_stretch_shear(Eigen::Ref<Eigen::Vector3d> x0, Eigen::Ref<Eigen::Vector3d> x1, double w0,
                         double w1, Eigen::Quaterniond& q, double wq, double rest_length,
                         const Eigen::Vector3d& lambda);
void apply_bend_twist(Eigen::Quaterniond& q0, double wq0, Eigen::Quaterniond& q1, double wq1,
                      const Eigen::Vector3d& lambda);
void apply_orientation_coupling(Eigen::Quaterniond& qp, double wp, Eigen::Quaterniond& qe,
                                double we, const Eigen::Vector3d& lambda);

/// Constraint values and Jacobians, shared by the Gauss-Seidel kernels above and the direct rod
/// solver (constraints/rod_direct_solver.hpp).
Eigen::Vector3d stretch_shear_violation(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                        const Eigen::Matrix3d& R, double rest_length);
/// `sign` is the factor that taking the w >= 0 representative of conj(q0) q1 puts on the Jacobian.
Eigen::Vector3d bend_twist_violation(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                                     const Eigen::Vector3d& rest_darboux, double& sign);

/// Elastic energies of the three constraint types at the current state [J].
double stretch_shear_energy(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                            const Eigen::Quaterniond& q, double rest_length,
                            const Eigen::Vector3d& compliance);
double bend_twist_energy(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                         const Eigen::Vector3d& rest_darboux, const Eigen::Vector3d& compliance);
double orientation_coupling_energy(const Eigen::Quaterniond& qp, const Eigen::Quaterniond& qe,
                                   const Eigen::Quaterniond& rest_relative, double compliance);

}  // namespace pbdwood
