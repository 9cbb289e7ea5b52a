#include "pbdwood/solver/group_strain.hpp"

#include "pbdwood/constraints/shape_matching.hpp"

namespace pbdwood {

wood::Vector6d group_strain(const Model& model, int g) {
  const ShapeMatchingGroups& G = model.groups;
  const Eigen::Matrix3d R = G.rotation[g].toRotationMatrix();
  // F = Apq S+ with S+ the pseudo-inverse of the rest moment S = sum m r r^T: P = S+ S projects
  // on the directions the members span, and along the others F is completed by R.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int k = G.begin(g); k < G.end(g); ++k) {
    const Eigen::Vector3d r = G.rest_offset(model.particles.rest_x, g, k);
    S.noalias() += model.particles.mass[G.members[k]] * r * r.transpose();
  }
  const Eigen::Matrix3d F = group_deformation_gradient(G, g, model.particles) +
                            R * (Eigen::Matrix3d::Identity() - G.rest_moment_inv[g] * S);
  const Eigen::Matrix3d Q0 = model.groups.rest_frame[g].toRotationMatrix();
  const Eigen::Matrix3d RtF = R.transpose() * F;
  const Eigen::Matrix3d e =
      Q0.transpose() * (0.5 * (RtF + RtF.transpose()) - Eigen::Matrix3d::Identity()) * Q0;
  wood::Vector6d v;
  v << e(0, 0), e(1, 1), e(2, 2), 2 * e(1, 2), 2 * e(0, 2), 2 * e(0, 1);
  return v;
}

}  // namespace pbdwood
