#pragma once
// Shape matching groups of oriented particles (Müller and Chentanez 2011, sec. 3-4): one group
// per particle, with its neighbours. Members are stored contiguously, group after group (CSR);
// groups are ordered by colour so that each colour is a contiguous, conflict-free range.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace pbdwood {

/// Largest group the kernels accept: the centre and its 18 face and edge neighbours (+ slack).
inline constexpr int kMaxGroupMembers = 32;

struct ShapeMatchingGroups {
  std::vector<int> offsets;  ///< G+1: members of group g are members[offsets[g] .. offsets[g+1])
  std::vector<int> members;  ///< M particle indices
  std::vector<int> centre;   ///< G: the particle each group was built around
  /// 3xG rest mass centre c0 of each group [m]. The rest offset of member k, r_k = X_i - c0, is
  /// recomputed from the particle's rest position (rest_offset()) instead of being stored per
  /// member: 24 B per member, 19 members per particle, is most of the model's memory otherwise.
  Eigen::Matrix3Xd rest_centroid;
  Eigen::Matrix3Xd
      lambda_x;  ///< 3xM XPBD multipliers of the position goals, fibre-frame components [kg m]
  Eigen::Matrix3Xd lambda_q;  ///< 3xM XPBD multipliers of the orientation goals [kg m^2]
  Eigen::Matrix3Xd
      kappa;  ///< 3xG stiffness per unit mass along the rest fibre axes L, R, T [1/s^2]
  std::vector<Eigen::Matrix3d> rest_frame;  ///< G: fibre frame at rest, columns L, R, T (world)
  std::vector<Eigen::Matrix3d>
      rest_moment_inv;  ///< G: (sum m r r^T)^-1, for the group's deformation gradient
  std::vector<Eigen::Quaterniond>
      rotation;  ///< G: optimal rotation, warm start for the next extraction
  std::vector<int>
      colour_offsets;  ///< C+1: groups of colour c are [colour_offsets[c], colour_offsets[c+1])

  /// r_k = X_i - c0 of member k (an index into members) of group g, from the rest positions 3xN.
  Eigen::Vector3d rest_offset(const Eigen::Matrix3Xd& rest_x, int g, int k) const {
    return rest_x.col(members[k]) - rest_centroid.col(g);
  }

  int size() const { return static_cast<int>(centre.size()); }
  int member_count() const { return static_cast<int>(members.size()); }
};

}  // namespace pbdwood
