#include "pbdwood/constraints/cosserat.hpp"

#include <algorithm>
#include <cassert>

#include "pbdwood/constraints/kernel_dispatch.hpp"
#include "pbdwood/constraints/lanes.hpp"
#include "pbdwood/model/quaternion.hpp"

namespace pbdwood {

Eigen::Vector3d stretch_shear_violation(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                        const Eigen::Matrix3d& R, double rest_length) {
  return R.transpose() * (x1 - x0) / rest_length - Eigen::Vector3d::UnitZ();
}

/// Im(conj(q0) q1) - Omega0, taking the representative of conj(q0) q1 with w >= 0 (q and -q are
/// one rotation; K&S eq. 42). `sign` returns the factor this choice puts on the Jacobian.
Eigen::Vector3d bend_twist_violation(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                                     const Eigen::Vector3d& rest_darboux, double& sign) {
  const Eigen::Quaterniond d = q0.conjugate() * q1;
  sign = d.w() >= 0 ? 1.0 : -1.0;
  return sign * d.vec() - rest_darboux;
}

namespace {

double quadratic_energy(const Eigen::Vector3d& C, const Eigen::Vector3d& compliance) {
  return 0.5 * (C.array().square() / compliance.array()).sum();
}

}  // namespace

namespace {

/// apply_stretch_shear with R = R(q) already formed: q * v = R v and q * e3 = R.col(2).
void apply_stretch_shear(Eigen::Ref<Eigen::Vector3d> x0, Eigen::Ref<Eigen::Vector3d> x1, double w0,
                         double w1, Eigen::Quaterniond& q, const Eigen::Matrix3d& R, double wq,
                         double inv_length, const Eigen::Vector3d& lambda) {
  const Eigen::Vector3d dl_world = R * lambda;
  x0 -= (w0 * inv_length) * dl_world;
  x1 += (w1 * inv_length) * dl_world;
  if (wq > 0) rotate_by(q, wq * dl_world.cross(R.col(2)));
}

/// (-C - alpha~ lambda) / (W + alpha~) per axis, 0 where W + alpha~ = 0 (an axis whose degrees of
/// freedom are all fixed and rigid cannot move).
Eigen::Vector3d xpbd_increment(const Eigen::Vector3d& C, const Eigen::Array3d& W,
                               const Eigen::Array3d& alpha_t, const Eigen::Vector3d& lambda) {
  Eigen::Vector3d d;
  for (int a = 0; a < 3; ++a) {
    const double denom = W[a] + alpha_t[a];
    d[a] = denom > 0 ? (-C[a] - alpha_t[a] * lambda[a]) / denom : 0.0;
  }
  return d;
}

}  // namespace

PBDWOOD_KERNEL void project_stretch_shear(Eigen::Ref<Eigen::Vector3d> x0,
                                          Eigen::Ref<Eigen::Vector3d> x1, double w0, double w1,
                                          Eigen::Quaterniond& q, double wq, double rest_length,
                                          const Eigen::Vector3d& compliance, double dt,
                                          Eigen::Ref<Eigen::Vector3d> lambda) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const double inv_length = 1.0 / rest_length;
  Eigen::Vector3d C = R.transpose() * (x1 - x0) * inv_length;
  C.z() -= 1.0;
  const double wp = (w0 + w1) * (inv_length * inv_length);
  const Eigen::Array3d W(wp + wq, wp + wq, wp);
  const Eigen::Array3d alpha_t = compliance.array() * (1.0 / (dt * dt));
  const Eigen::Vector3d dlambda = xpbd_increment(C, W, alpha_t, lambda);
  lambda += dlambda;
  apply_stretch_shear(x0, x1, w0, w1, q, R, wq, inv_length, dlambda);
}

void apply_stretch_shear(Eigen::Ref<Eigen::Vector3d> x0, Eigen::Ref<Eigen::Vector3d> x1, double w0,
                         double w1, Eigen::Quaterniond& q, double wq, double rest_length,
                         const Eigen::Vector3d& lambda) {
  apply_stretch_shear(x0, x1, w0, w1, q, q.toRotationMatrix(), wq, 1.0 / rest_length, lambda);
}

PBDWOOD_KERNEL void project_bend_twist(Eigen::Quaterniond& q0, double wq0, Eigen::Quaterniond& q1,
                                       double wq1, const Eigen::Vector3d& rest_darboux,
                                       const Eigen::Vector3d& compliance, double dt,
                                       Eigen::Ref<Eigen::Vector3d> lambda) {
  double sign = 1;
  const Eigen::Vector3d C = bend_twist_violation(q0, q1, rest_darboux, sign);
  const Eigen::Array3d alpha_t = compliance.array() * (1.0 / (dt * dt));
  const Eigen::Array3d W = Eigen::Array3d::Constant(0.25 * (wq0 + wq1));
  const Eigen::Vector3d dlambda = xpbd_increment(C, W, alpha_t, lambda);
  lambda += dlambda;
  apply_bend_twist(q0, wq0, q1, wq1, sign * dlambda);
}

void apply_bend_twist(Eigen::Quaterniond& q0, double wq0, Eigen::Quaterniond& q1, double wq1,
                      const Eigen::Vector3d& lambda) {
  const Eigen::Vector3d dtheta = 0.5 * (q0 * lambda);  // world frame
  if (wq0 > 0) rotate_by(q0, -wq0 * dtheta);
  if (wq1 > 0) rotate_by(q1, wq1 * dtheta);
}

PBDWOOD_KERNEL void project_orientation_coupling(Eigen::Quaterniond& qp, double wp,
                                                 Eigen::Quaterniond& qe, double we,
                                                 const Eigen::Quaterniond& rest_relative,
                                                 double compliance, double dt,
                                                 Eigen::Ref<Eigen::Vector3d> lambda) {
  const Eigen::Vector3d theta = rotation_difference(qp * rest_relative, qe);
  const double alpha_t = compliance / (dt * dt);
  const double denom = wp + we + alpha_t;
  if (denom == 0.0) return;
  const Eigen::Vector3d dlambda = (theta - alpha_t * lambda) / denom;
  lambda += dlambda;
  apply_orientation_coupling(qp, wp, qe, we, dlambda);
}

void apply_orientation_coupling(Eigen::Quaterniond& qp, double wp, Eigen::Quaterniond& qe,
                                double we, const Eigen::Vector3d& lambda) {
  if (we > 0) rotate_by(qe, we * lambda);
  if (wp > 0) rotate_by(qp, -wp * lambda);
}

double stretch_shear_energy(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                            const Eigen::Quaterniond& q, double rest_length,
                            const Eigen::Vector3d& compliance) {
  return quadratic_energy(stretch_shear_violation(x0, x1, q.toRotationMatrix(), rest_length),
                          compliance);
}

double bend_twist_energy(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1,
                         const Eigen::Vector3d& rest_darboux, const Eigen::Vector3d& compliance) {
  double sign = 1;
  return quadratic_energy(bend_twist_violation(q0, q1, rest_darboux, sign), compliance);
}

double orientation_coupling_energy(const Eigen::Quaterniond& qp, const Eigen::Quaterniond& qe,
                                   const Eigen::Quaterniond& rest_relative, double compliance) {
  return 0.5 * rotation_difference(qp * rest_relative, qe).squaredNorm() / compliance;
}

}  // namespace pbdwood

namespace pbdwood {

namespace {

using namespace lanes;

PBDWOOD_LANE Q4 gather_q(const std::vector<Eigen::Quaterniond>& q, const int (&index)[kLanes]) {
  Q4 r;
  for (int l = 0; l < kLanes; ++l) {
    const Eigen::Quaterniond& ql = q[index[l]];
    r.w[l] = ql.w(), r.x[l] = ql.x(), r.y[l] = ql.y(), r.z[l] = ql.z();
  }
  return r;
}
PBDWOOD_LANE V3 gather_col(const Eigen::Matrix3Xd& a, const int (&index)[kLanes]) {
  V3 r;
  for (int l = 0; l < kLanes; ++l)
    r.x[l] = a(0, index[l]), r.y[l] = a(1, index[l]), r.z[l] = a(2, index[l]);
  return r;
}
PBDWOOD_LANE void scatter_col(const V3& v, Eigen::Matrix3Xd& a, const int (&index)[kLanes],
                              int count) {
  for (int l = 0; l < count; ++l) {
    double* c = &a(0, index[l]);
    c[0] = v.x[l], c[1] = v.y[l], c[2] = v.z[l];
  }
}
PBDWOOD_LANE void scatter_q(const Q4& v, std::vector<Eigen::Quaterniond>& q,
                            const int (&index)[kLanes], int count) {
  for (int l = 0; l < count; ++l) {
    Eigen::Quaterniond& ql = q[index[l]];
    ql.w() = v.w[l], ql.x() = v.x[l], ql.y() = v.y[l], ql.z() = v.z[l];
  }
}
/// xpbd_increment lane-wise: (-C - alpha~ lambda) / (W + alpha~), 0 where W + alpha~ = 0.
PBDWOOD_LANE vd xpbd_increment(const vd& C, const vd& W, const vd& alpha_t, const vd& lambda) {
  const vd denom = W + alpha_t;
  const auto active = denom > 0.0;
  return select(active, (-C - alpha_t * lambda) / select(active, denom, splat(1)), splat(0));
}
/// Eigen's q * v (Quaternion::_transformVector): v + 2 w (q_v x v) + q_v x (2 q_v x v).
PBDWOOD_LANE V3 rotate(const Q4& q, const V3& v) {
  V3 uv = cross(q.vec(), v);
  uv = uv + uv;
  return v + q.w * uv + cross(q.vec(), uv);
}

PBDWOOD_LANE void stretch_shear_lanes(RodSet& rods, Particles& p, int k0, int count, double dt,
                                      bool first_iteration) {
  assert(count >= 1 && count <= kLanes);
  // Lanes past `count` repeat the last constraint (nothing written back).
  int k[kLanes], i0[kLanes], i1[kLanes], e[kLanes];
  vd w0, w1, wq, inv_length;
  V3 compliance;
  for (int l = 0; l < kLanes; ++l) {
    k[l] = k0 + std::min(l, count - 1);
    const StretchShearConstraint& s = rods.stretch_shear[k[l]];
    i0[l] = s.p0, i1[l] = s.p1, e[l] = s.edge;
    w0[l] = p.inv_mass[s.p0], w1[l] = p.inv_mass[s.p1], wq[l] = rods.edges.inv_inertia[s.edge];
    inv_length[l] = s.rest_length;
    compliance.x[l] = s.compliance.x(), compliance.y[l] = s.compliance.y(),
    compliance.z[l] = s.compliance.z();
  }
  inv_length = 1.0 / inv_length;
  const V3 x0 = gather_col(p.x, i0), x1 = gather_col(p.x, i1);
  const Q4 q = gather_q(rods.edges.q, e);
  V3 lambda = first_iteration ? zero3() : gather_col(rods.lambda_ss, k);

  const M3 R = rotation_matrix(q);
  V3 C = inv_length * transpose_times(R, x1 - x0);
  C.z = C.z - 1.0;
  const vd wp = (w0 + w1) * (inv_length * inv_length);
  const vd inv_dt2 = splat(1.0 / (dt * dt));
  const V3 alpha_t = inv_dt2 * compliance;
  const V3 dlambda = {xpbd_increment(C.x, wp + wq, alpha_t.x, lambda.x),
                      xpbd_increment(C.y, wp + wq, alpha_t.y, lambda.y),
                      xpbd_increment(C.z, wp, alpha_t.z, lambda.z)};
  lambda = lambda + dlambda;
  // apply_stretch_shear
  const V3 dl_world = R * dlambda;
  const V3 x0_new = x0 - (w0 * inv_length) * dl_world;
  const V3 x1_new = x1 + (w1 * inv_length) * dl_world;
  const Q4 q_new = select(wq > 0.0, rotated_by(q, wq * cross(dl_world, R.col(2))), q);

  scatter_col(lambda, rods.lambda_ss, k, count);
  scatter_col(x0_new, p.x, i0, count);
  scatter_col(x1_new, p.x, i1, count);
  scatter_q(q_new, rods.edges.q, e, count);
}

PBDWOOD_LANE void bend_twist_lanes(RodSet& rods, int k0, int count, double dt,
                                   bool first_iteration) {
  assert(count >= 1 && count <= kLanes);
  int k[kLanes], e0[kLanes], e1[kLanes];
  vd wq0, wq1;
  V3 rest, compliance;
  for (int l = 0; l < kLanes; ++l) {
    k[l] = k0 + std::min(l, count - 1);
    const BendTwistConstraint& b = rods.bend_twist[k[l]];
    e0[l] = b.e0, e1[l] = b.e1;
    wq0[l] = rods.edges.inv_inertia[b.e0], wq1[l] = rods.edges.inv_inertia[b.e1];
    rest.x[l] = b.rest_darboux.x(), rest.y[l] = b.rest_darboux.y(), rest.z[l] = b.rest_darboux.z();
    compliance.x[l] = b.compliance.x(), compliance.y[l] = b.compliance.y(),
    compliance.z[l] = b.compliance.z();
  }
  const Q4 q0 = gather_q(rods.edges.q, e0), q1 = gather_q(rods.edges.q, e1);
  V3 lambda = first_iteration ? zero3() : gather_col(rods.lambda_bt, k);

  // bend_twist_violation: the w >= 0 representative of conj(q0) q1.
  const Q4 d = conjugate(q0) * q1;
  const vd sign = select(d.w >= 0.0, splat(1), splat(-1));
  const V3 C = sign * d.vec() - rest;
  const V3 alpha_t = splat(1.0 / (dt * dt)) * compliance;
  const vd W = 0.25 * (wq0 + wq1);
  const V3 dlambda = {xpbd_increment(C.x, W, alpha_t.x, lambda.x),
                      xpbd_increment(C.y, W, alpha_t.y, lambda.y),
                      xpbd_increment(C.z, W, alpha_t.z, lambda.z)};
  lambda = lambda + dlambda;
  // apply_bend_twist with sign * dlambda
  const V3 dtheta = splat(0.5) * rotate(q0, sign * dlambda);
  const Q4 q0_new = select(wq0 > 0.0, rotated_by(q0, -wq0 * dtheta), q0);
  const Q4 q1_new = select(wq1 > 0.0, rotated_by(q1, wq1 * dtheta), q1);

  scatter_col(lambda, rods.lambda_bt, k, count);
  scatter_q(q0_new, rods.edges.q, e0, count);
  scatter_q(q1_new, rods.edges.q, e1, count);
}

PBDWOOD_LANE void coupling_lanes(RodSet& rods, Particles& p, int k0, int count, double dt,
                                 bool first_iteration) {
  assert(count >= 1 && count <= kLanes);
  int k[kLanes], ip[kLanes], e[kLanes];
  vd wp, we, compliance;
  Q4 rest;
  for (int l = 0; l < kLanes; ++l) {
    k[l] = k0 + std::min(l, count - 1);
    const CouplingConstraint& c = rods.coupling[k[l]];
    ip[l] = c.particle, e[l] = c.edge;
    wp[l] = p.inv_inertia[c.particle], we[l] = rods.edges.inv_inertia[c.edge];
    compliance[l] = c.compliance;
    rest.w[l] = c.rest_relative.w(), rest.x[l] = c.rest_relative.x(),
    rest.y[l] = c.rest_relative.y(), rest.z[l] = c.rest_relative.z();
  }
  const Q4 qp = gather_q(p.q, ip), qe = gather_q(rods.edges.q, e);
  V3 lambda = first_iteration ? zero3() : gather_col(rods.lambda_c, k);

  const V3 theta = rotation_difference(qp * rest, qe);
  const vd alpha_t = compliance / (dt * dt);
  const vd denom = wp + we + alpha_t;
  const auto active = denom != 0.0;  // the scalar kernel returns where denom = 0
  const vd inv_denom = select(active, 1.0 / select(active, denom, splat(1)), splat(0));
  const V3 dlambda = {(theta.x - alpha_t * lambda.x) * inv_denom,
                      (theta.y - alpha_t * lambda.y) * inv_denom,
                      (theta.z - alpha_t * lambda.z) * inv_denom};
  lambda = lambda + dlambda;
  // apply_orientation_coupling
  const Q4 qe_new = select(we > 0.0, rotated_by(qe, we * dlambda), qe);
  const Q4 qp_new = select(wp > 0.0, rotated_by(qp, -wp * dlambda), qp);

  scatter_col(lambda, rods.lambda_c, k, count);
  scatter_q(qe_new, rods.edges.q, e, count);
  scatter_q(qp_new, p.q, ip, count);
}

}  // namespace

PBDWOOD_KERNEL void project_stretch_shear_range(RodSet& rods, Particles& p, int first, int last,
                                                double dt, bool first_iteration) {
  for (int k = first; k < last; k += kRodBatch)
    stretch_shear_lanes(rods, p, k, std::min(kRodBatch, last - k), dt, first_iteration);
}
PBDWOOD_KERNEL void project_bend_twist_range(RodSet& rods, int first, int last, double dt,
                                             bool first_iteration) {
  for (int k = first; k < last; k += kRodBatch)
    bend_twist_lanes(rods, k, std::min(kRodBatch, last - k), dt, first_iteration);
}
PBDWOOD_KERNEL void project_orientation_coupling_range(RodSet& rods, Particles& p, int first,
                                                       int last, double dt, bool first_iteration) {
  for (int k = first; k < last; k += kRodBatch)
    coupling_lanes(rods, p, k, std::min(kRodBatch, last - k), dt, first_iteration);
}

}  // namespace pbdwood
