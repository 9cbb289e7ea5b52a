#pragma once
// Closed triangle surfaces for the mesh preprocessing tests, built in memory.
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood::test {

/// The box [lo, lo + size], 12 outward triangles.
inline SurfaceMesh box_surface(const Eigen::Vector3d& size,
                               const Eigen::Vector3d& lo = Eigen::Vector3d::Zero()) {
  SurfaceMesh m;
  m.vertices.resize(3, 8);
  for (int c = 0; c < 8; ++c)
    m.vertices.col(c) = lo + Eigen::Vector3d((c & 1) * size.x(), ((c >> 1) & 1) * size.y(),
                                             ((c >> 2) & 1) * size.z());
  const int f[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                        {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  m.triangles.resize(3, 12);
  for (int t = 0; t < 12; ++t) m.triangles.col(t) = Eigen::Vector3i(f[t][0], f[t][1], f[t][2]);
  return m;
}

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
