#pragma once
// XPBD projection of one shape matching group of oriented particles.
#include "pbdwood/model/particles.hpp"
#include "pbdwood/model/shape_matching_groups.hpp"

namespace pbdwood {

/// Moment matrix of group g including the oriented-particle term (Müller and Chentanez 2011,
/// eq. 8-9):  A = sum_i m_i (x_i - c) r_i^T + sum_i (m_i a_i^2 / 5) R(q_i) R(q0_i)^T,
/// with c the current mass centre; returns c through `centre`. A particle's rest orientation q0_i
/// is the identity (particles.hpp), so the second sum is sum_i (m_i a_i^2 / 5) R(q_i).
Eigen::Matrix3d group_moment_matrix(const ShapeMatchingGroups& groups, int g, const Particles& p,
                                    Eigen::Vector3d& centre);

/// What a projection does with the groups' XPBD multipliers, which start each substep at zero.
struct MultiplierUse {
  /// The substep's first iteration: the stored multipliers are stale and are taken as zero (the
  /// solver then needs no zeroing pass over the 6 doubles per member).
  bool first_iteration = false;
  /// Whose multipliers are written back: every group's (nullptr), or group g's where keep[g] != 0.
  /// The rest keep their stale values. In a substep's last iteration only the multipliers that
  /// something reads before the next substep need writing (Solver::project says which): at
  /// 100 k particles the others are 87 MB of stores per iteration.
  const unsigned char* keep = nullptr;

  bool writes(int g) const { return keep == nullptr || keep[g] != 0; }
};

/// Projects group g once. Goal positions g_i = c + R r_i and goal orientations R q0_i = R, with R
/// the rotation of A (warm-started in groups.rotation[g]). The error e_i = x_i - g_i is resolved in
/// the rotated fibre frame Q = R Q0 (groups.frame(g)), one XPBD constraint per axis a with
/// compliance alpha = 1 / (kappa_a m_i) (Macklin et al. 2016, "XPBD", eq. 18):
///   dlambda = (-C - alpha~ lambda) / (w_i + alpha~),  alpha~ = alpha / dt^2,  dx_i = w_i Q
///   dlambda.
/// The orientation goal uses kappa_q = mean(kappa) and the particle inertia in the same way.
void project_shape_matching_group(ShapeMatchingGroups& groups, int g, Particles& p, double dt,
                                  int rotation_iterations, MultiplierUse multipliers = {});

// kGroupBatch, kWideGroupBatch (model/shape_matching_groups.hpp): groups
// project_shape_matching_batch projects at once, one per SIMD lane. The solver takes 8 lanes where
// the CPU has AVX-512 (wide_kernels_supported(), kernel_dispatch.hpp), else 4.

/// Projects groups g0 .. g0 + count - 1 (1 <= count <= lanes) once, each exactly as
/// project_shape_matching_group does (same formulas, same order of terms per group; results
/// differ from it by FMA contraction and rounding only), one group per SIMD lane, with the
/// `lanes`-wide kernel: kGroupBatch, or kWideGroupBatch where wide_kernels_supported().
/// The groups must share no particle (one colour). Members are gathered into lane-interleaved
/// scratch; groups with fewer members than the largest of the batch are padded with zero-mass
/// dummy members, and the rotation extraction runs `rotation_iterations` masked sweeps, so the
/// arithmetic is branch-free.
void project_shape_matching_batch(ShapeMatchingGroups& groups, int g0, int count, Particles& p,
                                  double dt, int rotation_iterations,
                                  MultiplierUse multipliers = {}, int lanes = kGroupBatch);

/// Deformation gradient of group g by least squares, F = (sum m (x - c) r^T)(sum m r r^T)^-1.
Eigen::Matrix3d group_deformation_gradient(const ShapeMatchingGroups& groups, int g,
                                           const Particles& p);

}  // namespace pbdwood

namespace pbdwood {
/// Elastic energy of group g at the current state with its stored rotation [J]:
/// 1/2 sum_i m_i sum_a kappa_a C_a^2 + 1/2 sum_i I_i kappa_q |theta_i|^2.
double shape_matching_energy(const ShapeMatchingGroups& groups, int g, const Particles& p);
}  // namespace pbdwood
