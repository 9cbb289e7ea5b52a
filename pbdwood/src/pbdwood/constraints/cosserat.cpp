#include "pbdwood/constraints/cosserat.hpp"

#include "pbdwood/constraints/kernel_dispatch.hpp"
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
