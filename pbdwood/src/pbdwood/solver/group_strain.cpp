#include "pbdwood/solver/group_strain.hpp"

#include "pbdwood/constraints/shape_matching.hpp"

namespace pbdwood {

wood::Vector6d group_strain(const Model& model, int g) {
  const Eigen::Matrix3d F = group_deformation_gradient(model.groups, g, model.particles);
  const Eigen::Matrix3d R = model.groups.rotation[g].toRotationMatrix();
  const Eigen::Matrix3d Q0 = model.groups.rest_frame[g].toRotationMatrix();
  const Eigen::Matrix3d RtF = R.transpose() * F;
  const Eigen::Matrix3d e =
      Q0.transpose() * (0.5 * (RtF + RtF.transpose()) - Eigen::Matrix3d::Identity()) * Q0;
  wood::Vector6d v;
  v << e(0, 0), e(1, 1), e(2, 2), 2 * e(1, 2), 2 * e(0, 2), 2 * e(0, 1);
  return v;
}

}  // namespace pbdwood
