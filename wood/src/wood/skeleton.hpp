#pragma once
// A skeleton: segments with a radius at each end, the centreline (pith) of a branch, a fork or a
// small tree. It gives the shape (the union of the segments' truncated cones, which a generator
// turns into a surface) and the grain: L along the nearest segment, blended across junctions,
// R radial from the pith, T = L x R.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace wood {

struct SkeletonSegment {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d to = Eigen::Vector3d::Zero();    ///< [m]
  double radius_from = 0, radius_to = 0;           ///< [m], > 0
};

/// The fibre frame (columns L, R, T) at x for the skeleton's grain.
///  - L: the unit tangent of each segment, weighted by w_s = exp(-((d_s - d_min) / b)^2) with d_s
///    the distance from x to segment s, d_min the least of them and b the local radius (the
///    nearest segment's, interpolated along it) / 2, each tangent's sign taken along the nearest
///    segment's. Inside one segment far from its ends this is its tangent; across a junction it
///    turns smoothly over about a radius.
///  - R: the part of x - p normal to L, normalised, with p the nearest point of the nearest
///    segment (the pith); on the pith itself, where no radial direction exists, the unit vector
///    normal to L nearest to the world axis least aligned with L.
///  - T = L x R.
/// `segments` must not be empty.
Eigen::Matrix3d skeleton_frame(const std::vector<SkeletonSegment>& segments,
                               const Eigen::Vector3d& x);

}  // namespace wood
