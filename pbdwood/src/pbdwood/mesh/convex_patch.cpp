#include "pbdwood/mesh/convex_patch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace pbdwood {

SurfaceNear surface_planes(const SolidRegion& solid, const Eigen::Vector3d& site,
                           const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           std::vector<HalfSpace>& planes) {
  planes.clear();
  const std::vector<int> near = solid.triangles_meeting(lo, hi);
  if (near.empty()) return SurfaceNear::none;
  const SurfaceMesh& s = solid.surface();
  static const double rel =
      std::getenv("CONCAVE_TOL") ? std::atof(std::getenv("CONCAVE_TOL")) : 1e-12;
  const double tolerance = rel * (hi - lo).norm();

  std::vector<int> corners;
  corners.reserve(3 * near.size());
  for (int t : near) {
    const Eigen::Vector3d a = s.vertices.col(s.triangles(0, t));
    const Eigen::Vector3d b = s.vertices.col(s.triangles(1, t));
    const Eigen::Vector3d c = s.vertices.col(s.triangles(2, t));
    // Counter-clockwise seen from outside: (b - a) x (c - a) points out of the solid.
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const HalfSpace h{n, n.dot(a)};
    const bool seen = std::any_of(planes.begin(), planes.end(), [&](const HalfSpace& q) {
      return (q.normal - h.normal).norm() <= 1e-12 && std::abs(q.offset - h.offset) <= tolerance;
    });
    if (!seen) planes.push_back(h);
    for (int k = 0; k < 3; ++k) corners.push_back(s.triangles(k, t));
  }
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());

  for (const HalfSpace& h : planes) {
    // The site strictly inside, by more than rounding: voro++ cuts at this distance from it.
    bool convex = h.offset - h.normal.dot(site) > 1e-9 * (hi - lo).norm();
    for (std::size_t k = 0; convex && k < corners.size(); ++k)
      convex = h.normal.dot(s.vertices.col(corners[k])) - h.offset <= tolerance;
    if (!convex) {
      planes.clear();
      return SurfaceNear::other;
    }
  }
  return SurfaceNear::convex;
}

}  // namespace pbdwood
