#pragma once
// Rotational part of a 3x3 matrix by the warm-started iteration of Müller, Bender, Chentanez and
// Macklin 2016, "A robust method to extract the rotational part of deformations", eq. 7:
//   omega = sum_i r_i x a_i / (|sum_i r_i . a_i| + eps),  q <- exp(omega) q,
// where r_i, a_i are the columns of R(q) and A. Converges to the polar rotation of A and,
// unlike an SVD, never flips on inverted elements. Warm-starting from the last substep's
// rotation makes one or two iterations enough in a time-coherent simulation.
#include <Eigen/Geometry>

namespace pbdwood {

// Always inlined so that it is compiled for the clone of the kernel that calls it
// (constraints/kernel_dispatch.hpp).
[[gnu::always_inline]] inline void extract_rotation(const Eigen::Matrix3d& A, Eigen::Quaterniond& q,
                                                    int max_iterations, double tolerance = 1e-12) {
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Eigen::Vector3d omega_num =
        R.col(0).cross(A.col(0)) + R.col(1).cross(A.col(1)) + R.col(2).cross(A.col(2));
    const double denom =
        std::abs(R.col(0).dot(A.col(0)) + R.col(1).dot(A.col(1)) + R.col(2).dot(A.col(2))) + 1e-300;
    const Eigen::Vector3d omega = (1.0 / denom) * omega_num;
    if (omega.squaredNorm() < tolerance * tolerance) break;  // |omega| < tolerance
    // exp(omega) to first order, renormalised: the fixed point is the same and it needs no
    // trigonometry; steps are small once warm-started.
    const Eigen::Quaterniond dq(1.0, 0.5 * omega.x(), 0.5 * omega.y(), 0.5 * omega.z());
    q = dq * q;
    q.normalize();
  }
}

}  // namespace pbdwood
