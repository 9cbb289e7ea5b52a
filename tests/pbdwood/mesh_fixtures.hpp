#pragma once
// Closed triangle surfaces for the mesh preprocessing tests, built in memory.
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood::test {

using pbdwood::box_surface;

/// A closed prism of `segments` sides approximating the cylinder of `radius` along x from 0 to
/// `length`, its axis through (0, cy, cz); the caps are fans about their centres.
inline SurfaceMesh cylinder_surface(double radius, double length, int segments, double cy = 0,
                                    double cz = 0) {
  SurfaceMesh m;
  const int n = segments;
  m.vertices.resize(3, 2 * n + 2);
  for (int e = 0; e < 2; ++e) {
    for (int k = 0; k < n; ++k) {
      const double t = 2 * M_PI * k / n;
      m.vertices.col(e * n + k) =
          Eigen::Vector3d(e * length, cy + radius * std::cos(t), cz + radius * std::sin(t));
    }
    m.vertices.col(2 * n + e) = Eigen::Vector3d(e * length, cy, cz);
  }
  std::vector<Eigen::Vector3i> t;
  for (int k = 0; k < n; ++k) {
    const int a = k, b = (k + 1) % n;
    // Side quads, outward: counter-clockwise seen from outside.
    t.emplace_back(a, b, n + b);
    t.emplace_back(a, n + b, n + a);
    t.emplace_back(2 * n, b, a);              // x = 0 cap, normal -x
    t.emplace_back(2 * n + 1, n + a, n + b);  // x = length cap, normal +x
  }
  m.triangles.resize(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) m.triangles.col(static_cast<Eigen::Index>(i)) = t[i];
  return m;
}

}  // namespace pbdwood::test
