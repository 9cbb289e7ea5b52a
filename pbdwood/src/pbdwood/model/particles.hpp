#pragma once
// Oriented particles (Müller and Chentanez 2011, "Solid simulation with oriented particles").
// Structure of arrays: column i of every 3xN array belongs to particle i.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace pbdwood {

using QuaternionArray = std::vector<Eigen::Quaterniond>;

struct Particles {
  Eigen::Matrix3Xd rest_x;  ///< 3xN rest positions [m]
  Eigen::Matrix3Xd x;       ///< 3xN current positions [m]
  Eigen::Matrix3Xd x_prev;  ///< 3xN positions at the start of the substep [m]
  Eigen::Matrix3Xd v;       ///< 3xN linear velocities [m/s]
  /// N orientations: each particle's rotation from its rest orientation, which is the identity
  /// for every particle (a sphere has no preferred axes; the fibre frame is carried by the
  /// groups' rest frames and the rod edges). The dynamics do not depend on that choice: a
  /// constant rest orientation q0 multiplies every q on the right, and the integration, the
  /// angular velocity and the constraints are all invariant under q -> q q0.
  QuaternionArray q;
  QuaternionArray q_prev;  ///< N orientations at the start of the substep
  Eigen::Matrix3Xd omega;  ///< 3xN angular velocities, world frame [rad/s]
  Eigen::VectorXd mass;    ///< N masses [kg]
  Eigen::VectorXd
      inv_mass;            ///< N inverse masses, 0 for kinematic (clamped/driven) particles [1/kg]
  Eigen::VectorXd radius;  ///< N ellipsoid radius (spheres) [m]; inertia 2/5 m r^2
  Eigen::VectorXd
      inv_inertia;  ///< N inverse of the isotropic moment of inertia, 0 if kinematic [1/(kg m^2)]
  Eigen::Matrix3Xd force;  ///< 3xN external force applied this substep [N]

  int size() const { return static_cast<int>(x.cols()); }
  void resize(int n);
};

}  // namespace pbdwood
