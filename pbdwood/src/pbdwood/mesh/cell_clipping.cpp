#include "pbdwood/mesh/cell_clipping.hpp"

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

#include "pbdwood/mesh/cgal_mesh.hpp"
#include "pbdwood/model/fracture_mesh.hpp"

namespace pbdwood {

namespace PMP = CGAL::Polygon_mesh_processing;
using Point = CgalPoint;
using Mesh = CgalMesh;

namespace {

/// The particle across a wall of the container or the reach cube: none (it bounds the cell only
/// where no material is).
int across(int voro_neighbour) { return voro_neighbour >= 0 ? voro_neighbour : kSurfaceFace; }

Eigen::Vector3d vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

/// The centroid and area of triangle f.
std::pair<Eigen::Vector3d, double> centroid_and_area(const Mesh& m, Mesh::Face_index f) {
  std::array<Eigen::Vector3d, 3> p;
  int k = 0;
  for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
    p[k++] = vec(m.point(v));
  return {(p[0] + p[1] + p[2]) / 3.0, 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm()};
}

}  // namespace

CellSurface convex_cell(const VoroCell& c) {
  CellSurface s;
  const Eigen::Index nv = static_cast<Eigen::Index>(c.vertices.size() / 3);
  s.vertices = Eigen::Map<const Eigen::Matrix3Xd>(c.vertices.data(), 3, nv);
  std::vector<Eigen::Vector3i> t;
  std::size_t k = 0;
  for (std::size_t f = 0; f < c.neighbours.size(); ++f) {
    const int order = c.face_vertices[k];
    const int* id = &c.face_vertices[k + 1];
    for (int m = 1; m + 1 < order; ++m) {
      t.emplace_back(id[0], id[m + 1], id[m]);
      s.neighbour.push_back(across(c.neighbours[f]));
    }
    k += static_cast<std::size_t>(order) + 1;
  }
  s.triangles.resize(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) s.triangles.col(static_cast<Eigen::Index>(i)) = t[i];
  s.volume = c.volume;
  return s;
}

int across_triangle(const Eigen::Matrix3Xd& x, int i, const VoroCell& c,
                    const Eigen::Vector3d& centroid, double reach) {
  // A triangle on the bisector of i and j: its centroid c has n . (c - m) = 0, n the unit normal
  // (x_j - x_i) / |x_j - x_i|, m the midpoint; up to the rounding of the corefinement's
  // constructions, far below 1e-8 of the cell's size.
  int neighbour = kSurfaceFace;
  double nearest = 1e-8 * reach;
  for (int j : c.neighbours) {
    if (j < 0) continue;
    const Eigen::Vector3d n = (x.col(j) - x.col(i)).normalized();
    const double d = std::abs(n.dot(centroid - 0.5 * (x.col(i) + x.col(j))));
    if (d <= nearest) {
      nearest = d;
      neighbour = j;
    }
  }
  return neighbour;
}

std::optional<CellSurface> cut_by_surface_patch(const Eigen::Matrix3Xd& x, int i, const VoroCell& c,
                                                const SolidRegion& solid, double reach) {
  const double undecided = 1e-9 * reach;
  // The convex cell, and the surface triangles that meet its bounding box.
  const CellSurface convex = convex_cell(c);
  Mesh cell = to_cgal(convex.vertices, convex.triangles);
  const Eigen::Vector3d lo = convex.vertices.rowwise().minCoeff().transpose(),
                        hi = convex.vertices.rowwise().maxCoeff().transpose();
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-6 * (hi - lo).norm());
  const std::vector<int> near = solid.triangles_meeting(lo - pad, hi + pad);
  const SurfaceMesh& s = solid.surface();
  Mesh patch;
  {
    std::unordered_map<int, Mesh::Vertex_index> local;
    const auto vertex = [&](int id) {
      const auto [it, fresh] = local.try_emplace(id);
      if (fresh) {
        const Eigen::Vector3d p = s.vertices.col(id);
        it->second = patch.add_vertex(Point(p.x(), p.y(), p.z()));
      }
      return it->second;
    };
    for (int t : near)
      patch.add_face(vertex(s.triangles(0, t)), vertex(s.triangles(1, t)),
                     vertex(s.triangles(2, t)));
  }

  auto cell_curve = cell.add_property_map<Mesh::Edge_index, bool>("e:curve", false).first;
  auto patch_curve = patch.add_property_map<Mesh::Edge_index, bool>("e:curve", false).first;
  PMP::corefine(cell, patch, CGAL::parameters::edge_is_constrained_map(cell_curve),
                CGAL::parameters::edge_is_constrained_map(patch_curve));

  // The kept triangles, as points; welded below by their exact coordinates.
  std::vector<std::array<Point, 3>> kept;
  std::vector<int> kept_neighbour;
  const auto keep = [&](const Mesh& m, Mesh::Face_index f, int neighbour) {
    std::array<Point, 3> t;
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m)) t[k++] = m.point(v);
    kept.push_back(t);
    kept_neighbour.push_back(neighbour);
  };

  // Each mesh splits along the curves into pieces wholly on one side of the other: of each piece,
  // the centroid of its largest triangle decides, and a piece whose centroid lies within 1e-9
  // reach of the other mesh is left undecided.
  const auto pieces_of = [&](const Mesh& m, const auto& curve, auto inside) {
    auto piece = m.property_map<Mesh::Face_index, std::size_t>("f:piece").first;
    const std::size_t count =
        PMP::connected_components(m, piece, CGAL::parameters::edge_is_constrained_map(curve));
    std::vector<double> largest(count, -1);
    std::vector<Eigen::Vector3d> probe(count);
    for (Mesh::Face_index f : m.faces()) {
      const auto [centroid, area] = centroid_and_area(m, f);
      if (area > largest[piece[f]]) {
        largest[piece[f]] = area;
        probe[piece[f]] = centroid;
      }
    }
    std::vector<signed char> side(count);  // 1 kept, 0 dropped, -1 undecided
    for (std::size_t p = 0; p < count; ++p) side[p] = inside(probe[p]);
    std::vector<signed char> out(m.number_of_faces());
    for (Mesh::Face_index f : m.faces()) out[f.idx()] = side[piece[f]];
    return out;
  };
  cell.add_property_map<Mesh::Face_index, std::size_t>("f:piece");
  patch.add_property_map<Mesh::Face_index, std::size_t>("f:piece");
  // The cell's surface: inside the solid.
  const std::vector<signed char> cell_side =
      pieces_of(cell, cell_curve, [&](const Eigen::Vector3d& p) -> signed char {
        if (solid.distance_to_surface(p) < undecided) return -1;
        return solid.inside(p) ? 1 : 0;
      });
  // The patch: inside the convex cell.
  const std::vector<HalfSpace> planes = convex_faces(c.vertices, c.face_vertices);
  const std::vector<signed char> patch_side =
      pieces_of(patch, patch_curve, [&](const Eigen::Vector3d& p) -> signed char {
        double outside = -std::numeric_limits<double>::infinity();
        for (const HalfSpace& h : planes) outside = std::max(outside, h.normal.dot(p) - h.offset);
        if (std::abs(outside) < undecided) return -1;
        return outside < 0 ? 1 : 0;
      });
  if (std::find(cell_side.begin(), cell_side.end(), -1) != cell_side.end() ||
      std::find(patch_side.begin(), patch_side.end(), -1) != patch_side.end())
    return std::nullopt;
  for (Mesh::Face_index f : cell.faces())
    if (cell_side[f.idx()])
      keep(cell, f, across_triangle(x, i, c, centroid_and_area(cell, f).first, reach));
  for (Mesh::Face_index f : patch.faces())
    if (patch_side[f.idx()]) keep(patch, f, kSurfaceFace);
  if (kept.empty()) return std::nullopt;

  // Weld, and check that every directed edge meets its reverse exactly once: a closed,
  // consistently oriented surface.
  CellSurface out;
  std::map<std::array<double, 3>, int> index;
  std::vector<Eigen::Vector3d> points;
  out.triangles.resize(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t t = 0; t < kept.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Point& p = kept[t][k];
      const auto [it, fresh] =
          index.try_emplace({p.x(), p.y(), p.z()}, static_cast<int>(points.size()));
      if (fresh) points.push_back(vec(p));
      out.triangles(k, static_cast<Eigen::Index>(t)) = it->second;
    }
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index t = 0; t < out.triangles.cols(); ++t)
    for (int k = 0; k < 3; ++k) ++edges[{out.triangles(k, t), out.triangles((k + 1) % 3, t)}];
  for (const auto& [e, count] : edges) {
    const auto back = edges.find({e.second, e.first});
    if (count != 1 || back == edges.end() || back->second != 1) return std::nullopt;
  }
  out.vertices.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k)
    out.vertices.col(static_cast<Eigen::Index>(k)) = points[k];
  out.neighbour = std::move(kept_neighbour);
  // The enclosed volume: the sum of the signed tetrahedra from the first vertex.
  const Eigen::Vector3d o = out.vertices.col(0);
  for (Eigen::Index t = 0; t < out.triangles.cols(); ++t)
    out.volume += (out.vertices.col(out.triangles(0, t)) - o)
                      .dot((out.vertices.col(out.triangles(1, t)) - o)
                               .cross(out.vertices.col(out.triangles(2, t)) - o)) /
                  6.0;
  if (!(out.volume > 0)) return std::nullopt;
  return out;
}

CellSurface intersect_with_closed_surface(const Eigen::Matrix3Xd& x, int i, const VoroCell& c,
                                          const SurfaceMesh& closed, double reach) {
  const CellSurface convex = convex_cell(c);
  Mesh cell = to_cgal(convex.vertices, convex.triangles);
  Mesh solid = to_cgal(closed);
  Mesh result;
  if (!PMP::corefine_and_compute_intersection(cell, solid, result))
    throw std::runtime_error("Voronoi fracture mesh: the cell of particle " + std::to_string(i) +
                             " intersected with the solid is not a manifold surface");
  const double volume = PMP::volume(result);
  const SurfaceMesh r = from_cgal(std::move(result));
  CellSurface s;
  s.vertices = r.vertices;
  s.triangles = r.triangles;
  for (Eigen::Index t = 0; t < s.triangles.cols(); ++t) {
    const Eigen::Vector3d centroid =
        (s.vertices.col(s.triangles(0, t)) + s.vertices.col(s.triangles(1, t)) +
         s.vertices.col(s.triangles(2, t))) /
        3.0;
    s.neighbour.push_back(across_triangle(x, i, c, centroid, reach));
  }
  s.volume = volume;
  return s;
}

}  // namespace pbdwood
