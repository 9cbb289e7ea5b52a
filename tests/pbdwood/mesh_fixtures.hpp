#pragma once
// Closed triangle surfaces for the mesh preprocessing tests, built in memory.
#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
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

/// Writes `m` as a gmsh MSH 2.2 ASCII surface whose triangle f belongs to the physical surface
/// names[group[f]] (one elementary entity per group, tag = physical tag = index + 1).
inline void write_msh_with_groups(const std::filesystem::path& file, const SurfaceMesh& m,
                                  const std::vector<int>& group,
                                  const std::vector<std::string>& names) {
  std::ofstream f(file);
  f.precision(17);
  f << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n" << names.size() << "\n";
  for (std::size_t g = 0; g < names.size(); ++g) f << "2 " << g + 1 << " \"" << names[g] << "\"\n";
  f << "$EndPhysicalNames\n$Nodes\n" << m.vertices.cols() << "\n";
  for (Eigen::Index i = 0; i < m.vertices.cols(); ++i)
    f << i + 1 << " " << m.vertices(0, i) << " " << m.vertices(1, i) << " " << m.vertices(2, i)
      << "\n";
  f << "$EndNodes\n$Elements\n" << m.triangles.cols() << "\n";
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t)
    f << t + 1 << " 2 2 " << group[t] + 1 << " " << group[t] + 1 << " " << m.triangles(0, t) + 1
      << " " << m.triangles(1, t) + 1 << " " << m.triangles(2, t) + 1 << "\n";
  f << "$EndElements\n";
}

/// A fork: two prongs 0.1 m long, 0.02 m wide and 0.02 m apart, joined for x < 0.03, 0.03 m thick
/// (the U of the outline below extruded along z).
inline SurfaceMesh fork_surface() {
  SurfaceMesh fork;
  // The U as the union of boxes is not one closed surface; build it from the outline.
  const double L = 0.1, w = 0.02, g = 0.02, base = 0.03, d = 0.03;
  const std::vector<Eigen::Vector2d> outline = {
      {0, 0}, {L, 0}, {L, w}, {base, w}, {base, w + g}, {L, w + g}, {L, 2 * w + g}, {0, 2 * w + g}};
  const int n = static_cast<int>(outline.size());
  fork.vertices.resize(3, 2 * n);
  for (int e = 0; e < 2; ++e)
    for (int k = 0; k < n; ++k)
      fork.vertices.col(e * n + k) = Eigen::Vector3d(outline[k].x(), outline[k].y(), e * d);
  std::vector<Eigen::Vector3i> t;
  for (int k = 0; k < n; ++k) {
    const int a = k, b = (k + 1) % n;
    t.emplace_back(a, b, n + b);
    t.emplace_back(a, n + b, n + a);
  }
  // The caps: the outline split into three convex pieces, each a fan.
  for (const std::vector<int>& piece :
       {std::vector<int>{0, 1, 2, 3}, std::vector<int>{3, 4, 7, 0}, std::vector<int>{4, 5, 6, 7}})
    for (std::size_t k = 1; k + 1 < piece.size(); ++k) {
      t.emplace_back(piece[0], piece[k + 1], piece[k]);              // z = 0, normal -z
      t.emplace_back(n + piece[0], n + piece[k], n + piece[k + 1]);  // z = d, normal +z
    }
  fork.triangles.resize(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i)
    fork.triangles.col(static_cast<Eigen::Index>(i)) = t[i];
  return fork;
}

}  // namespace pbdwood::test
