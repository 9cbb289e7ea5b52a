#pragma once
// Lane-parallel arithmetic for kernels that project kLanes = 4 constraints of one colour at once
// (one constraint per lane; a colour's constraints share no degree of freedom, so a batch of them
// is conflict-free). The lane type is a GCC vector extension of 4 doubles (GCC manual, "Using
// Vector Instructions through Built-in Functions"): the x86-64-v3 clone of a kernel
// (kernel_dispatch.hpp) computes on one AVX2 register per value, the baseline clone on two SSE2
// registers. Generic vectors rather than <experimental/simd> because the latter picks its
// register width from the compile-time target macros, which target_clones does not change: the
// AVX2 clone would still get the SSE2 layout. Every helper is always inlined into the kernel
// (and so into each clone); nothing here crosses a function-call boundary, which is why the
// psABI note about passing 32-byte vectors without AVX does not apply and is silenced.
//
// The helpers repeat Eigen's formulas term for term (Quaternion::toRotationMatrix, the quaternion
// product, normalize), so that a lane computes what the scalar kernel computes, up to FMA
// contraction and rounding.
#include <cmath>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace pbdwood::lanes {

inline constexpr int kLanes = 4;
using vd = double __attribute__((vector_size(kLanes * sizeof(double))));

#define PBDWOOD_LANE [[gnu::always_inline]] inline

PBDWOOD_LANE vd splat(double s) { return vd{s, s, s, s}; }
/// Lane-wise square root (vsqrtpd; needs -fno-math-errno on the calling file to vectorise).
PBDWOOD_LANE vd sqrt(const vd& a) {
  vd r;
  for (int l = 0; l < kLanes; ++l) r[l] = std::sqrt(a[l]);
  return r;
}
/// Lane-wise choice: where `take_a` is non-zero (a comparison result), a, else b.
template <class Mask>
PBDWOOD_LANE vd select(const Mask& take_a, const vd& a, const vd& b) {
  return take_a ? a : b;
}
PBDWOOD_LANE vd abs(const vd& a) { return a < 0.0 ? -a : a; }

struct V3 {
  vd x, y, z;
};
PBDWOOD_LANE V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
PBDWOOD_LANE V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
PBDWOOD_LANE V3 operator*(const vd& s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
PBDWOOD_LANE V3& operator+=(V3& a, const V3& b) { return a = a + b; }
PBDWOOD_LANE vd dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
PBDWOOD_LANE V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class Mask>
PBDWOOD_LANE V3 select(const Mask& take_a, const V3& a, const V3& b) {
  return {select(take_a, a.x, b.x), select(take_a, a.y, b.y), select(take_a, a.z, b.z)};
}
PBDWOOD_LANE V3 zero3() { return {splat(0), splat(0), splat(0)}; }

/// 3x3 matrix, element (r, c) in m[r][c].
struct M3 {
  vd m[3][3];
  PBDWOOD_LANE V3 col(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
};
PBDWOOD_LANE V3 operator*(const M3& A, const V3& v) {
  return {A.m[0][0] * v.x + A.m[0][1] * v.y + A.m[0][2] * v.z,
          A.m[1][0] * v.x + A.m[1][1] * v.y + A.m[1][2] * v.z,
          A.m[2][0] * v.x + A.m[2][1] * v.y + A.m[2][2] * v.z};
}
/// A^T v.
PBDWOOD_LANE V3 transpose_times(const M3& A, const V3& v) {
  return {A.m[0][0] * v.x + A.m[1][0] * v.y + A.m[2][0] * v.z,
          A.m[0][1] * v.x + A.m[1][1] * v.y + A.m[2][1] * v.z,
          A.m[0][2] * v.x + A.m[1][2] * v.y + A.m[2][2] * v.z};
}
PBDWOOD_LANE M3 operator*(const M3& A, const M3& B) {
  M3 C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      C.m[r][c] = A.m[r][0] * B.m[0][c] + A.m[r][1] * B.m[1][c] + A.m[r][2] * B.m[2][c];
  return C;
}

/// Quaternion (w, x, y, z) per lane.
struct Q4 {
  vd w, x, y, z;
  PBDWOOD_LANE V3 vec() const { return {x, y, z}; }
};
PBDWOOD_LANE Q4 conjugate(const Q4& q) { return {q.w, -q.x, -q.y, -q.z}; }
/// Hamilton product a b (Eigen's quat_product).
PBDWOOD_LANE Q4 operator*(const Q4& a, const Q4& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z, a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x};
}
/// q / |q| (Eigen's normalize; one division for the four components).
PBDWOOD_LANE Q4 normalized(const Q4& q) {
  const vd inv = 1.0 / sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}
template <class Mask>
PBDWOOD_LANE Q4 select(const Mask& take_a, const Q4& a, const Q4& b) {
  return {select(take_a, a.w, b.w), select(take_a, a.x, b.x), select(take_a, a.y, b.y),
          select(take_a, a.z, b.z)};
}
/// R(q) of a unit quaternion (Eigen's Quaternion::toRotationMatrix).
PBDWOOD_LANE M3 rotation_matrix(const Q4& q) {
  const vd tx = 2.0 * q.x, ty = 2.0 * q.y, tz = 2.0 * q.z;
  const vd twx = tx * q.w, twy = ty * q.w, twz = tz * q.w;
  const vd txx = tx * q.x, txy = ty * q.x, txz = tz * q.x;
  const vd tyy = ty * q.y, tyz = tz * q.y, tzz = tz * q.z;
  M3 R;
  R.m[0][0] = 1.0 - (tyy + tzz);
  R.m[0][1] = txy - twz;
  R.m[0][2] = txz + twy;
  R.m[1][0] = txy + twz;
  R.m[1][1] = 1.0 - (txx + tzz);
  R.m[1][2] = tyz - twx;
  R.m[2][0] = txz - twy;
  R.m[2][1] = tyz + twx;
  R.m[2][2] = 1.0 - (txx + tyy);
  return R;
}
/// rotate_by (model/quaternion.hpp) lane-wise: normalize(q + 0.5 (dtheta, 0) q).
PBDWOOD_LANE Q4 rotated_by(const Q4& q, const V3& dtheta) {
  const V3 qv = q.vec();
  const V3 dv = q.w * dtheta + cross(dtheta, qv);
  const vd dw = -dot(dtheta, qv);
  return normalized(Q4{q.w + 0.5 * dw, q.x + 0.5 * dv.x, q.y + 0.5 * dv.y, q.z + 0.5 * dv.z});
}
/// rotation_difference(a, b) (model/quaternion.hpp) lane-wise: 2 Im(a conj(b)), shorter arc.
PBDWOOD_LANE V3 rotation_difference(const Q4& a, const Q4& b) {
  const Q4 d = a * conjugate(b);
  const vd two = select(d.w < 0.0, splat(-2.0), splat(2.0));
  return two * d.vec();
}

/// extract_rotation (rotation_extraction.hpp) lane-wise, with the same early exit per lane: a lane
/// whose step fell below `tolerance` keeps its rotation for the remaining iterations (a mask,
/// not a branch).
PBDWOOD_LANE void extract_rotation(const M3& A, Q4& q, int max_iterations,
                                   double tolerance = 1e-12) {
  vd done = splat(0);
  for (int it = 0; it < max_iterations; ++it) {
    const M3 R = rotation_matrix(q);
    const V3 omega_num =
        cross(R.col(0), A.col(0)) + cross(R.col(1), A.col(1)) + cross(R.col(2), A.col(2));
    const vd denom =
        abs(dot(R.col(0), A.col(0)) + dot(R.col(1), A.col(1)) + dot(R.col(2), A.col(2))) + 1e-300;
    const V3 omega = {omega_num.x / denom, omega_num.y / denom, omega_num.z / denom};
    const vd angle = sqrt(dot(omega, omega));
    done = select(angle < tolerance, splat(1), done);
    const Q4 dq{splat(1.0), 0.5 * omega.x, 0.5 * omega.y, 0.5 * omega.z};
    q = select(done != 0.0, q, normalized(dq * q));
  }
}

}  // namespace pbdwood::lanes

#pragma GCC diagnostic pop
