#include "wood/skeleton.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wood {

namespace {

struct Nearest {
  double distance;
  double t;  ///< parameter of the nearest point along the segment, in [0, 1]
};

Nearest nearest_on(const SkeletonSegment& s, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = s.to - s.from;
  const double t = std::clamp((x - s.from).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return {(x - (s.from + t * d)).norm(), t};
}

}  // namespace

Eigen::Matrix3d skeleton_frame(const std::vector<SkeletonSegment>& segments,
                               const Eigen::Vector3d& x) {
  std::size_t best = 0;
  Nearest nb{std::numeric_limits<double>::infinity(), 0};
  std::vector<Nearest> near(segments.size());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    near[s] = nearest_on(segments[s], x);
    if (near[s].distance < nb.distance) {
      nb = near[s];
      best = s;
    }
  }
  const SkeletonSegment& sb = segments[best];
  const Eigen::Vector3d tb = (sb.to - sb.from).normalized();
  const double b = 0.5 * (sb.radius_from + nb.t * (sb.radius_to - sb.radius_from));
  Eigen::Vector3d L = Eigen::Vector3d::Zero();
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const double z = (near[s].distance - nb.distance) / b;
    if (z > 6) continue;  // weight below 1e-15
    Eigen::Vector3d t = (segments[s].to - segments[s].from).normalized();
    if (t.dot(tb) < 0) t = -t;
    L += std::exp(-z * z) * t;
  }
  L.normalize();
  const Eigen::Vector3d pith = sb.from + nb.t * (sb.to - sb.from);
  Eigen::Vector3d r = x - pith;
  r -= r.dot(L) * L;
  if (!(r.norm() > 1e-12 * (1 + x.norm()))) {
    int axis = 0;
    L.cwiseAbs().minCoeff(&axis);
    r = Eigen::Vector3d::Unit(axis) - L[axis] * L;
  }
  const Eigen::Vector3d R = r.normalized();
  Eigen::Matrix3d Q;
  Q << L, R, L.cross(R);
  return Q;
}

}  // namespace wood
