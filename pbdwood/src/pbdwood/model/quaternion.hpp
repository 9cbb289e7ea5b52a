#pragma once
// Small quaternion helpers used by the constraint kernels. Eigen stores (x, y, z, w).
#include <Eigen/Geometry>

namespace pbdwood {

using Eigen::Quaterniond;
using Eigen::Vector3d;

/// q <- normalize(q + 0.5 * (dtheta, 0) (x) q): first-order update by a world-frame rotation
/// vector dtheta (Müller and Chentanez 2011, eq. 2; Kugelstadt and Schömer 2016, eq. 33).
// Always inlined so that it is compiled for the clone of the kernel that calls it
// (constraints/kernel_dispatch.hpp).
[[gnu::always_inline]] inline void rotate_by(Quaterniond& q, const Vector3d& dtheta) {
  // (dtheta, 0) (x) q = (q_w dtheta + dtheta x q_v,  -dtheta . q_v), without the zero products.
  const Vector3d dv = q.w() * dtheta + dtheta.cross(q.vec());
  const double dw = -dtheta.dot(q.vec());
  q.vec() += 0.5 * dv;
  q.w() += 0.5 * dw;
  q.normalize();
}

/// Rotation vector theta with exp(theta) ~ a * b^-1 for nearby a, b: theta = 2 Im(a b^-1), taking
/// the shorter arc (sign of w). Exact to second order in the angle.
inline Vector3d rotation_difference(const Quaterniond& a, const Quaterniond& b) {
  Quaterniond d = a * b.conjugate();
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  return 2.0 * d.vec();
}

/// Jacobians of rotation_difference(a, b) = 2 Im(D), D = a conj(b) taken with w >= 0 (sign s),
/// for world-frame increments a <- exp(t) a and b <- exp(t) b: from (t/2, 0) D and D (-t/2, 0),
///   d/dt_a = s (D_w 1 - [D_v]x),   d/dt_b = -s (D_w 1 + [D_v]x)   (first order in t).
inline Eigen::Matrix3d rotation_difference_jacobian_a(const Quaterniond& D) {
  Eigen::Matrix3d X;
  X << 0, -D.z(), D.y(), D.z(), 0, -D.x(), -D.y(), D.x(), 0;
  return (D.w() >= 0 ? 1.0 : -1.0) * (D.w() * Eigen::Matrix3d::Identity() - X);
}
inline Eigen::Matrix3d rotation_difference_jacobian_b(const Quaterniond& D) {
  Eigen::Matrix3d X;
  X << 0, -D.z(), D.y(), D.z(), 0, -D.x(), -D.y(), D.x(), 0;
  return (D.w() >= 0 ? -1.0 : 1.0) * (D.w() * Eigen::Matrix3d::Identity() + X);
}

}  // namespace pbdwood
