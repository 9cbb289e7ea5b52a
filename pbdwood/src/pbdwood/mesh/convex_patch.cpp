#include "pbdwood/mesh/convex_patch.hpp"

#include <algorithm>
#include <cmath>

namespace pbdwood {

namespace {

/// Whether the triangle (a, b, c) comes within `tolerance` of the convex region bounded by
/// `faces`: the triangle clipped by each face plane in turn (Sutherland and Hodgman) keeps a
/// point.
bool meets(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
           const std::vector<HalfSpace>& faces, double tolerance, std::vector<Eigen::Vector3d>& in,
           std::vector<Eigen::Vector3d>& out) {
  in.assign({a, b, c});
  for (const HalfSpace& h : faces) {
    out.clear();
    for (std::size_t k = 0; k < in.size(); ++k) {
      const Eigen::Vector3d& p = in[k];
      const Eigen::Vector3d& q = in[(k + 1) % in.size()];
      const double dp = h.normal.dot(p) - h.offset - tolerance;
      const double dq = h.normal.dot(q) - h.offset - tolerance;
      if (dp <= 0) out.push_back(p);
      if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) out.push_back(p + dp / (dp - dq) * (q - p));
    }
    if (out.empty()) return false;
    std::swap(in, out);
  }
  return true;
}

}  // namespace

std::vector<HalfSpace> convex_faces(const std::vector<double>& vertices,
                                    const std::vector<int>& face_vertices) {
  std::vector<HalfSpace> faces;
  const auto at = [&](int id) {
    return Eigen::Vector3d(vertices[3 * id], vertices[3 * id + 1], vertices[3 * id + 2]);
  };
  for (std::size_t k = 0; k < face_vertices.size();) {
    const int order = face_vertices[k];
    const int* id = &face_vertices[k + 1];
    // Newell's normal of the clockwise polygon points inward.
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), centre = Eigen::Vector3d::Zero();
    for (int m = 0; m < order; ++m) {
      const Eigen::Vector3d p = at(id[m]), q = at(id[(m + 1) % order]);
      n += p.cross(q);
      centre += p / order;
    }
    n = -n.normalized();
    faces.push_back({n, n.dot(centre)});
    k += static_cast<std::size_t>(order) + 1;
  }
  return faces;
}

SurfaceNear surface_planes(const SolidRegion& solid, const Eigen::Vector3d& site,
                           const std::vector<double>& cell_vertices,
                           const std::vector<HalfSpace>& cell_faces,
                           std::vector<HalfSpace>& planes) {
  planes.clear();
  Eigen::Vector3d lo = site, hi = site;
  for (std::size_t v = 0; v + 2 < cell_vertices.size(); v += 3) {
    const Eigen::Vector3d p(cell_vertices[v], cell_vertices[v + 1], cell_vertices[v + 2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double diagonal = (hi - lo).norm();
  const double tolerance = 1e-12 * diagonal;
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-9 * diagonal);
  const SurfaceMesh& s = solid.surface();
  std::vector<int> near = solid.triangles_meeting(lo - pad, hi + pad);
  // Of the triangles that meet the cell's box, those that meet the cell (to 1e-9 of its size).
  std::vector<Eigen::Vector3d> in, out;
  near.erase(std::remove_if(near.begin(), near.end(),
                            [&](int t) {
                              return !meets(s.vertices.col(s.triangles(0, t)),
                                            s.vertices.col(s.triangles(1, t)),
                                            s.vertices.col(s.triangles(2, t)), cell_faces,
                                            1e-9 * diagonal, in, out);
                            }),
             near.end());
  if (near.empty()) return SurfaceNear::none;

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
    bool convex = h.offset - h.normal.dot(site) > 1e-9 * diagonal;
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
