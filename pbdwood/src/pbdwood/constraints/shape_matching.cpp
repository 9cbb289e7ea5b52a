#include "pbdwood/constraints/shape_matching.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>

#include "pbdwood/constraints/kernel_dispatch.hpp"
#include "pbdwood/constraints/lanes.hpp"
#include "pbdwood/constraints/rotation_extraction.hpp"
#include "pbdwood/model/quaternion.hpp"

namespace pbdwood {

namespace {

/// What the gather pass keeps of each member for the projection, so that the member's particle
/// data is read once and the relative orientation is formed once.
struct MemberScratch {
  Eigen::Vector3d x[kMaxGroupMembers];     ///< current positions
  Eigen::Vector3d r[kMaxGroupMembers];     ///< rest offsets X_i - c0
  Eigen::Quaterniond p[kMaxGroupMembers];  ///< q_i conj(q0_i), the member's rotation from rest
};

/// One pass over the members of group g: centre c and moment matrix A (see the header). With
/// `scratch`, also keeps each member's position, rest offset and rotation from rest.
[[gnu::always_inline]] inline Eigen::Matrix3d gather_group(const ShapeMatchingGroups& groups, int g,
                                                           const Particles& p,
                                                           Eigen::Vector3d& centre,
                                                           MemberScratch* scratch) {
  // sum_i m_i r_i = 0 (r_i are relative to the rest mass centre), so the centroid drops out of
  // sum_i m_i (x_i - c) r_i^T, and c and A are gathered in one pass.
  const int begin = groups.offsets[g], end = groups.offsets[g + 1];
  const Eigen::Vector3d c0 = groups.rest_centroid.col(g);
  double total_mass = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int k = begin; k < end; ++k) {
    const int i = groups.members[k];
    const double m = p.mass[i];
    const Eigen::Vector3d x = p.x.col(i);
    const Eigen::Vector3d r = p.rest_x.col(i) - c0;
    const Eigen::Vector3d mx = m * x;
    c += mx;
    total_mass += m;
    A.noalias() += mx * r.transpose();
    // Oriented-particle term: a sphere of radius a has  integral x x^T dm = (m a^2 / 5) I.
    const Eigen::Quaterniond rel = p.q[i] * p.rest_q[i].conjugate();
    A.noalias() += (0.2 * m * p.radius[i] * p.radius[i]) * rel.toRotationMatrix();
    if (scratch) {
      const int j = k - begin;
      scratch->x[j] = x;
      scratch->r[j] = r;
      scratch->p[j] = rel;
    }
  }
  centre = c / total_mass;
  return A;
}

}  // namespace

Eigen::Matrix3d group_moment_matrix(const ShapeMatchingGroups& groups, int g, const Particles& p,
                                    Eigen::Vector3d& centre) {
  return gather_group(groups, g, p, centre, nullptr);
}

PBDWOOD_KERNEL void project_shape_matching_group(ShapeMatchingGroups& groups, int g, Particles& p,
                                                 double dt, int rotation_iterations,
                                                 bool first_iteration) {
  const int begin = groups.offsets[g], end = groups.offsets[g + 1];
  assert(end - begin <= kMaxGroupMembers);
  MemberScratch s;
  Eigen::Vector3d c;
  const Eigen::Matrix3d A = gather_group(groups, g, p, c, &s);
  Eigen::Quaterniond& rotation = groups.rotation[g];
  extract_rotation(A, rotation, rotation_iterations);
  const Eigen::Matrix3d R = rotation.toRotationMatrix();
  const Eigen::Matrix3d Q = R * groups.rest_frame[g];
  const Eigen::Vector3d kappa = groups.kappa.col(g);
  const double kappa_q = kappa.mean();
  const double inv_dt2 = 1.0 / (dt * dt);
  // XPBD update with alpha~ = w beta, beta = 1 / (kappa dt^2), per axis:
  //   dlambda = (-C - alpha~ lambda) / (w + alpha~) = gamma (-C / w) - gamma beta lambda,
  //   gamma = 1 / (1 + beta) = kappa / (kappa + 1/dt^2),  gamma beta = (1/dt^2) / (kappa + 1/dt^2),
  // the same algebra as the header's formula with the divisions by kappa hoisted out of the
  // member loop (and finite at kappa = 0, where the goal is inactive and lambda decays to 0).
  const Eigen::Array3d gamma = kappa.array() / (kappa.array() + inv_dt2);
  const Eigen::Array3d gamma_beta = inv_dt2 / (kappa.array() + inv_dt2);
  const double gamma_q = kappa_q / (kappa_q + inv_dt2);
  const double gamma_beta_q = inv_dt2 / (kappa_q + inv_dt2);

  // Pass 1: the XPBD corrections of every member (Jacobi within the group: one goal, one R),
  // and, in the same sweep, the net torque and inertia tensor for pass 2 (both use the positions
  // before any correction).
  Eigen::Vector3d dx[kMaxGroupMembers], dtheta[kMaxGroupMembers];
  bool kinematic = false;
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  double j_iso = 0;                                // sum m |r|^2 + I
  Eigen::Matrix3d j_rr = Eigen::Matrix3d::Zero();  // sum m r r^T
  for (int k = begin; k < end; ++k) {
    const int i = groups.members[k], j = k - begin;
    const double w = p.inv_mass[i];
    dx[j].setZero();
    dtheta[j].setZero();
    if (first_iteration) {
      groups.lambda_x.col(k).setZero();
      groups.lambda_q.col(k).setZero();
    }
    if (w == 0.0) {  // kinematic particle: its goal pulls nothing, and it can take any torque
      kinematic = true;
      continue;
    }
    const Eigen::Vector3d rel_x = s.x[j] - c;
    const Eigen::Vector3d C = Q.transpose() * (rel_x - R * s.r[j]);
    auto lambda = groups.lambda_x.col(k);
    const Eigen::Vector3d dlambda =
        (gamma * (-C.array() / w) - gamma_beta * lambda.array()).matrix();
    lambda += dlambda;
    dx[j] = w * (Q * dlambda);

    const double wq = p.inv_inertia[i];
    const double m = p.mass[i];
    torque += m * rel_x.cross(dx[j]);
    j_rr.noalias() += (m * rel_x) * rel_x.transpose();
    j_iso += m * rel_x.squaredNorm();
    if (wq == 0.0) continue;
    // Goal orientation R q0_i; theta = 2 Im(R q0_i conj(q_i)) = 2 Im(R conj(p_i)), C = -theta.
    const Eigen::Vector3d theta = rotation_difference(rotation, s.p[j]);
    const double spin = 1.0 / wq;
    auto lq = groups.lambda_q.col(k);
    const Eigen::Vector3d dlq = gamma_q * spin * theta - gamma_beta_q * lq;
    lq += dlq;
    dtheta[j] = wq * dlq;
    torque += spin * dtheta[j];
    j_iso += spin;
  }

  // Pass 2: internal forces of a free group must exert no net torque. With anisotropic kappa, and
  // with R biased by the orientation term, the corrections above carry a small rigid rotation
  // that would change angular momentum; remove it: J domega = sum m r x dx + sum I dtheta,
  // J = sum (m |r|^2 + I) 1 - m r r^T.
  Eigen::Vector3d domega = Eigen::Vector3d::Zero();
  if (!kinematic) {
    const Eigen::Matrix3d J = j_iso * Eigen::Matrix3d::Identity() - j_rr;
    // J is symmetric positive definite and well conditioned (sum I > 0 bounds it below): the
    // closed-form (cofactor) 3x3 inverse is exact enough and a tenth of an LDLT's cost.
    domega = J.inverse() * torque;
  }
  for (int k = begin; k < end; ++k) {
    const int i = groups.members[k], j = k - begin;
    if (p.inv_mass[i] == 0.0) continue;
    p.x.col(i) += dx[j] - domega.cross(s.x[j] - c);
    if (p.inv_inertia[i] > 0.0) rotate_by(p.q[i], dtheta[j] - domega);
  }
}

namespace {

/// What the batched kernel keeps of member slot j of the kLanes groups (lane l: member j of
/// group g0 + l), lane-interleaved. Lanes past a group's member count hold a dummy member:
/// zero mass, inverse mass and inverse inertia, at the origin, identity orientation.
struct MemberSlot {
  lanes::V3 x;  ///< current position
  lanes::V3 r;  ///< rest offset X_i - c0
  lanes::Q4 q;  ///< current orientation
  lanes::Q4 p;  ///< q_i conj(q0_i)
  lanes::vd m, w, wq, radius;
  lanes::V3 lx, lq;  ///< multipliers (zero in the first iteration)
  lanes::V3 dx, dtheta;
};

}  // namespace

PBDWOOD_KERNEL void project_shape_matching_batch(ShapeMatchingGroups& groups, int g0, int count,
                                                 Particles& p, double dt, int rotation_iterations,
                                                 bool first_iteration) {
  using namespace lanes;
  assert(count >= 1 && count <= kLanes);
  // Lanes past `count` repeat the last group (finite data, nothing written back).
  int group[kLanes], begin[kLanes], size[kLanes];
  int slots = 0;
  for (int l = 0; l < kLanes; ++l) {
    group[l] = g0 + std::min(l, count - 1);
    begin[l] = groups.offsets[group[l]];
    size[l] = groups.offsets[group[l] + 1] - begin[l];
    slots = std::max(slots, size[l]);
  }
  assert(slots <= kMaxGroupMembers);

  // Gather: scalar loads into the lane-interleaved slots (the per-lane arithmetic follows in
  // separate loops, so that it reads the slots as whole registers).
  MemberSlot s[kMaxGroupMembers];
  vd kinematic = splat(0);  // 1 in the lanes whose group has a kinematic member
  Q4 rotation;
  M3 Q0;
  V3 kappa, c0;
  for (int l = 0; l < kLanes; ++l) {
    const int g = group[l];
    const Eigen::Quaterniond& qg = groups.rotation[g];
    rotation.w[l] = qg.w(), rotation.x[l] = qg.x(), rotation.y[l] = qg.y(), rotation.z[l] = qg.z();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) Q0.m[a][b][l] = groups.rest_frame[g](a, b);
    kappa.x[l] = groups.kappa(0, g), kappa.y[l] = groups.kappa(1, g),
    kappa.z[l] = groups.kappa(2, g);
    c0.x[l] = groups.rest_centroid(0, g), c0.y[l] = groups.rest_centroid(1, g),
    c0.z[l] = groups.rest_centroid(2, g);
    // Real members (the multipliers start at zero in the substep's first iteration), then the
    // dummies up to the batch's largest group.
    for (int j = 0; j < size[l]; ++j) {
      MemberSlot& sj = s[j];
      const int k = begin[l] + j, i = groups.members[k];
      sj.x.x[l] = p.x(0, i), sj.x.y[l] = p.x(1, i), sj.x.z[l] = p.x(2, i);
      sj.r.x[l] = p.rest_x(0, i), sj.r.y[l] = p.rest_x(1, i), sj.r.z[l] = p.rest_x(2, i);
      const Eigen::Quaterniond &qi = p.q[i], &q0i = p.rest_q[i];
      sj.q.w[l] = qi.w(), sj.q.x[l] = qi.x(), sj.q.y[l] = qi.y(), sj.q.z[l] = qi.z();
      sj.p.w[l] = q0i.w(), sj.p.x[l] = q0i.x(), sj.p.y[l] = q0i.y(), sj.p.z[l] = q0i.z();
      sj.m[l] = p.mass[i], sj.w[l] = p.inv_mass[i], sj.wq[l] = p.inv_inertia[i];
      sj.radius[l] = p.radius[i];
      if (p.inv_mass[i] == 0.0) kinematic[l] = 1;
    }
    if (first_iteration) {
      for (int j = 0; j < size[l]; ++j) {
        MemberSlot& sj = s[j];
        sj.lx.x[l] = sj.lx.y[l] = sj.lx.z[l] = 0;
        sj.lq.x[l] = sj.lq.y[l] = sj.lq.z[l] = 0;
      }
    } else {
      for (int j = 0; j < size[l]; ++j) {
        MemberSlot& sj = s[j];
        const int k = begin[l] + j;
        sj.lx.x[l] = groups.lambda_x(0, k), sj.lx.y[l] = groups.lambda_x(1, k),
        sj.lx.z[l] = groups.lambda_x(2, k);
        sj.lq.x[l] = groups.lambda_q(0, k), sj.lq.y[l] = groups.lambda_q(1, k),
        sj.lq.z[l] = groups.lambda_q(2, k);
      }
    }
    for (int j = size[l]; j < slots; ++j) {  // dummy member: exact zeros in every sum below
      MemberSlot& sj = s[j];
      sj.x.x[l] = sj.x.y[l] = sj.x.z[l] = 0;
      sj.r.x[l] = c0.x[l], sj.r.y[l] = c0.y[l], sj.r.z[l] = c0.z[l];
      sj.q.w[l] = sj.p.w[l] = 1;
      sj.q.x[l] = sj.q.y[l] = sj.q.z[l] = sj.p.x[l] = sj.p.y[l] = sj.p.z[l] = 0;
      sj.m[l] = sj.w[l] = sj.wq[l] = sj.radius[l] = 0;
      sj.lx.x[l] = sj.lx.y[l] = sj.lx.z[l] = 0;
      sj.lq.x[l] = sj.lq.y[l] = sj.lq.z[l] = 0;
    }
  }

  // Centre and moment matrix, as gather_group: c = sum m x / sum m,
  // A = sum m x r^T + sum (m a^2 / 5) R(q_i conj(q0_i)).
  vd total_mass = splat(0);
  V3 c = zero3();
  M3 A;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) A.m[a][b] = splat(0);
  for (int j = 0; j < slots; ++j) {
    MemberSlot& sj = s[j];
    sj.r = sj.r - c0;
    const V3 mx = sj.m * sj.x;
    c += mx;
    total_mass += sj.m;
    sj.p = sj.q * conjugate(sj.p);
    const M3 Rp = rotation_matrix(sj.p);
    const vd orient = 0.2 * sj.m * sj.radius * sj.radius;
    const vd mxv[3] = {mx.x, mx.y, mx.z}, rv[3] = {sj.r.x, sj.r.y, sj.r.z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) A.m[a][b] += mxv[a] * rv[b];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) A.m[a][b] += orient * Rp.m[a][b];
  }
  c = V3{c.x / total_mass, c.y / total_mass, c.z / total_mass};

  extract_rotation(A, rotation, rotation_iterations);
  const M3 R = rotation_matrix(rotation);
  const M3 Q = R * Q0;
  const vd inv_dt2 = splat(1.0 / (dt * dt));
  const vd kappa_q = (kappa.x + kappa.y + kappa.z) / 3.0;
  // The scalar kernel's XPBD coefficients (see project_shape_matching_group).
  const V3 gamma = {kappa.x / (kappa.x + inv_dt2), kappa.y / (kappa.y + inv_dt2),
                    kappa.z / (kappa.z + inv_dt2)};
  const V3 gamma_beta = {inv_dt2 / (kappa.x + inv_dt2), inv_dt2 / (kappa.y + inv_dt2),
                         inv_dt2 / (kappa.z + inv_dt2)};
  const vd gamma_q = kappa_q / (kappa_q + inv_dt2);
  const vd gamma_beta_q = inv_dt2 / (kappa_q + inv_dt2);

  // Pass 1 (Jacobi within each group), with the torque and inertia sums for pass 2. Kinematic and
  // dummy members get exact-zero corrections and add exact zeros to the sums, as the scalar
  // kernel's `continue`s do.
  V3 torque = zero3();
  vd j_iso = splat(0);
  vd j_rr[6] = {splat(0), splat(0), splat(0), splat(0), splat(0), splat(0)};  // xx xy xz yy yz zz
  for (int j = 0; j < slots; ++j) {
    MemberSlot& sj = s[j];
    const auto movable = sj.w > 0.0;
    const vd m = select(movable, sj.m, splat(0));
    const V3 rel_x = sj.x - c;
    const V3 C = transpose_times(Q, rel_x - R * sj.r);
    const vd w_safe = select(movable, sj.w, splat(1));
    const V3 dl = select(movable,
                         V3{gamma.x * (-C.x / w_safe) - gamma_beta.x * sj.lx.x,
                            gamma.y * (-C.y / w_safe) - gamma_beta.y * sj.lx.y,
                            gamma.z * (-C.z / w_safe) - gamma_beta.z * sj.lx.z},
                         zero3());
    sj.lx += dl;
    sj.dx = sj.w * (Q * dl);
    torque += m * cross(rel_x, sj.dx);
    const V3 mr = m * rel_x;
    j_rr[0] += mr.x * rel_x.x, j_rr[1] += mr.x * rel_x.y, j_rr[2] += mr.x * rel_x.z;
    j_rr[3] += mr.y * rel_x.y, j_rr[4] += mr.y * rel_x.z, j_rr[5] += mr.z * rel_x.z;
    j_iso += m * dot(rel_x, rel_x);
    // Goal orientation R q0_i: theta = 2 Im(R conj(p_i)).
    const auto oriented = movable & (sj.wq > 0.0);
    const V3 theta = rotation_difference(rotation, sj.p);
    const vd spin = select(oriented, 1.0 / select(oriented, sj.wq, splat(1)), splat(0));
    const V3 dlq = select(oriented, (gamma_q * spin) * theta - gamma_beta_q * sj.lq, zero3());
    sj.lq += dlq;
    sj.dtheta = sj.wq * dlq;
    torque += spin * sj.dtheta;
    j_iso += spin;
  }

  // Pass 2: J domega = torque, J = j_iso 1 - sum m r r^T (symmetric), by its adjugate.
  const vd a = j_iso - j_rr[0], b = -j_rr[1], cc = -j_rr[2], d = j_iso - j_rr[3], e = -j_rr[4],
           f = j_iso - j_rr[5];
  const vd adj00 = d * f - e * e, adj01 = cc * e - b * f, adj02 = b * e - cc * d;
  const vd adj11 = a * f - cc * cc, adj12 = b * cc - a * e, adj22 = a * d - b * b;
  const vd inv_det = 1.0 / (a * adj00 + b * adj01 + cc * adj02);
  const V3 domega = select(kinematic == 0.0,
                           V3{inv_det * (adj00 * torque.x + adj01 * torque.y + adj02 * torque.z),
                              inv_det * (adj01 * torque.x + adj11 * torque.y + adj12 * torque.z),
                              inv_det * (adj02 * torque.x + adj12 * torque.y + adj22 * torque.z)},
                           zero3());

  // New positions and orientations lane-wise, then the scatter of the real lanes and members.
  // Kinematic members get back exactly what they had (dx = 0 and, in their group, domega = 0;
  // their orientation is selected), so every real member is written without a test.
  for (int j = 0; j < slots; ++j) {
    MemberSlot& sj = s[j];
    sj.x = sj.x + (sj.dx - cross(domega, sj.x - c));
    sj.q = select((sj.w > 0.0) & (sj.wq > 0.0), rotated_by(sj.q, sj.dtheta - domega), sj.q);
  }
  for (int l = 0; l < count; ++l) {
    Eigen::Quaterniond& qg = groups.rotation[group[l]];
    qg.w() = rotation.w[l], qg.x() = rotation.x[l], qg.y() = rotation.y[l], qg.z() = rotation.z[l];
    for (int j = 0; j < size[l]; ++j) {
      const MemberSlot& sj = s[j];
      const int k = begin[l] + j, i = groups.members[k];
      double* lx = &groups.lambda_x(0, k);
      double* lq = &groups.lambda_q(0, k);
      lx[0] = sj.lx.x[l], lx[1] = sj.lx.y[l], lx[2] = sj.lx.z[l];
      lq[0] = sj.lq.x[l], lq[1] = sj.lq.y[l], lq[2] = sj.lq.z[l];
      double* x = &p.x(0, i);
      x[0] = sj.x.x[l], x[1] = sj.x.y[l], x[2] = sj.x.z[l];
      Eigen::Quaterniond& qi = p.q[i];
      qi.w() = sj.q.w[l], qi.x() = sj.q.x[l], qi.y() = sj.q.y[l], qi.z() = sj.q.z[l];
    }
  }
}

Eigen::Matrix3d group_deformation_gradient(const ShapeMatchingGroups& groups, int g,
                                           const Particles& p) {
  const int begin = groups.offsets[g], end = groups.offsets[g + 1];
  double total_mass = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = begin; k < end; ++k) {
    const int i = groups.members[k];
    c += p.mass[i] * p.x.col(i);
    total_mass += p.mass[i];
  }
  c /= total_mass;
  Eigen::Matrix3d Apq = Eigen::Matrix3d::Zero();
  for (int k = begin; k < end; ++k) {
    const int i = groups.members[k];
    Apq.noalias() +=
        (p.mass[i] * (p.x.col(i) - c)) * groups.rest_offset(p.rest_x, g, k).transpose();
  }
  return Apq * groups.rest_moment_inv[g];
}

}  // namespace pbdwood

namespace pbdwood {

double shape_matching_energy(const ShapeMatchingGroups& groups, int g, const Particles& p) {
  Eigen::Vector3d c;
  const Eigen::Matrix3d A = group_moment_matrix(groups, g, p, c);
  Eigen::Quaterniond rotation = groups.rotation[g];
  extract_rotation(A, rotation, 20);
  const Eigen::Matrix3d R = rotation.toRotationMatrix();
  const Eigen::Matrix3d Q = R * groups.rest_frame[g];
  const Eigen::Vector3d kappa = groups.kappa.col(g);
  const double kappa_q = kappa.mean();
  double energy = 0;
  for (int k = groups.offsets[g]; k < groups.offsets[g + 1]; ++k) {
    const int i = groups.members[k];
    const Eigen::Vector3d C =
        Q.transpose() * (p.x.col(i) - c - R * groups.rest_offset(p.rest_x, g, k));
    energy += 0.5 * p.mass[i] * kappa.dot(C.cwiseAbs2());
    const double inertia = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    energy +=
        0.5 * inertia * kappa_q * rotation_difference(rotation * p.rest_q[i], p.q[i]).squaredNorm();
  }
  return energy;
}

}  // namespace pbdwood
