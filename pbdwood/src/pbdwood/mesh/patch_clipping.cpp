#include "pbdwood/mesh/patch_clipping.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "pbdwood/mesh/convex_patch.hpp"
#include "pbdwood/model/fracture_mesh.hpp"

namespace pbdwood {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Fb =
    CGAL::Triangulation_face_base_with_info_2<int, Kernel,
                                              CGAL::Constrained_triangulation_face_base_2<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
/// Constraints that cross throw: on a face they can only cross through rounding.
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::No_constraint_intersection_tag>;

/// A decision the clipping cannot take with certainty: the cell is refused.
struct Uncertain {};

/// How a point was made, with the indices that name it (the key of the point table).
enum Kind : int {
  kCorner,            ///< a vertex of the cell: its voro++ index
  kSurfaceVertex,     ///< a vertex of the surface
  kEdgeAndPlane,      ///< a surface edge (lower, higher vertex) and a cell plane
  kTriangleAndPlanes  ///< a surface triangle and two cell planes (lower, higher): a cell edge
};
using Key = std::array<int, 4>;

/// A vertex of a triangle being clipped, and where the edge from it to the next vertex lies: on
/// cell plane `edge` >= 0, or on the triangle's own edge -1 - edge (from its corner -1 - edge).
struct PolygonVertex {
  int point;
  int edge;
};

/// The clipping of one cell; see the header for the method.
class CellClip {
 public:
  CellClip(const VoroCell& c, const SurfaceMesh& s, double tolerance)
      : m_cell(c), m_surface(s), m_tolerance(tolerance) {
    m_planes = convex_faces(c.vertices, c.face_vertices);
    // voro++ lists each face's vertices clockwise seen from outside; keep them counter-clockwise.
    for (std::size_t k = 0; k < c.face_vertices.size();) {
      const int order = c.face_vertices[k];
      std::vector<int> corners(
          c.face_vertices.begin() + static_cast<std::ptrdiff_t>(k) + 1,
          c.face_vertices.begin() + static_cast<std::ptrdiff_t>(k) + 1 + order);
      std::reverse(corners.begin(), corners.end());
      m_corners.push_back(std::move(corners));
      k += static_cast<std::size_t>(order) + 1;
    }
    for (int f = 0; f < faces(); ++f) {
      const std::vector<int>& v = m_corners[f];
      for (std::size_t m = 0; m < v.size(); ++m) m_face_of_edge[{v[m], v[(m + 1) % v.size()]}] = f;
    }
    m_curve.resize(m_corners.size());
    m_corner_side.assign(c.vertices.size() / 3, -1);
  }

  int faces() const { return static_cast<int>(m_corners.size()); }

  /// Surface triangle t within the cell: its polygon, as a fan of triangles on the surface, and
  /// its edges on the cell's planes, reversed, as the curves on the faces.
  void clip_triangle(int t) {
    std::vector<PolygonVertex> poly, next;
    for (int e = 0; e < 3; ++e)
      poly.push_back({point({kSurfaceVertex, m_surface.triangles(e, t), 0, 0}, -1, -1), -1 - e});
    std::vector<double> d;
    for (int k = 0; k < faces() && !poly.empty(); ++k) {
      d.resize(poly.size());
      bool any_out = false, any_in = false;
      for (std::size_t m = 0; m < poly.size(); ++m) {
        d[m] = distance(poly[m].point, k);
        (d[m] < 0 ? any_in : any_out) = true;
      }
      if (!any_out) continue;
      next.clear();
      if (any_in)
        for (std::size_t m = 0; m < poly.size(); ++m) {
          const std::size_t n = (m + 1) % poly.size();
          const bool in = d[m] < 0, next_in = d[n] < 0;
          if (in) next.push_back(poly[m]);
          if (in == next_in) continue;
          const int x = crossing(t, poly[m], poly[n], d[m], d[n], k);
          // Leaving, the polygon runs along plane k to where it enters again.
          next.push_back({x, in ? k : poly[m].edge});
        }
      std::swap(poly, next);
    }
    if (poly.empty()) return;
    if (poly.size() < 3) throw Uncertain{};
    for (std::size_t m = 1; m + 1 < poly.size(); ++m) {
      m_triangles.push_back({poly[0].point, poly[m].point, poly[m + 1].point});
      m_neighbour.push_back(kSurfaceFace);
    }
    for (std::size_t m = 0; m < poly.size(); ++m)
      if (poly[m].edge >= 0)
        m_curve[poly[m].edge].push_back({poly[(m + 1) % poly.size()].point, poly[m].point});
  }

  /// The faces' parts inside the solid, after every triangle is clipped.
  void face_parts(const SolidRegion& solid) {
    std::vector<signed char> side(m_corners.size(), -1);
    for (int k = 0; k < faces(); ++k)
      if (!m_curve[k].empty()) {
        crossed_face(k);
        side[k] = 2;  // done
      }
    // The faces the surface does not cross: on the side of their corners.
    for (;;) {
      bool progress = true;
      while (progress) {
        progress = false;
        for (int k = 0; k < faces(); ++k) {
          if (side[k] != -1) continue;
          signed char s = -1;
          for (int v : m_corners[k])
            if (m_corner_side[v] != -1) {
              if (s != -1 && s != m_corner_side[v]) throw Uncertain{};
              s = m_corner_side[v];
            }
          if (s == -1) continue;
          whole_face(k, s);
          side[k] = s;
          progress = true;
        }
      }
      const auto open = std::find(side.begin(), side.end(), -1);
      if (open == side.end()) break;
      // No face beside it is known: the surface crosses no face of the cell near it.
      const int k = static_cast<int>(open - side.begin());
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int v : m_corners[k]) centre += corner(v);
      centre /= static_cast<double>(m_corners[k].size());
      if (solid.distance_to_surface(centre) < m_tolerance) throw Uncertain{};
      const signed char s = solid.inside(centre) ? 1 : 0;
      whole_face(k, s);
      side[k] = s;
    }
  }

  /// The closed surface of the cell within the solid, or Uncertain if it is not closed.
  CellSurface result(const Eigen::Vector3d& origin) const {
    CellSurface out;
    if (m_triangles.empty()) throw Uncertain{};
    // Every directed edge once, and its reverse once: closed and consistently oriented.
    std::vector<std::pair<int, int>> edges;
    edges.reserve(3 * m_triangles.size());
    for (const std::array<int, 3>& t : m_triangles) {
      if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) throw Uncertain{};
      for (int k = 0; k < 3; ++k) edges.emplace_back(t[k], t[(k + 1) % 3]);
    }
    std::sort(edges.begin(), edges.end());
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (e + 1 < edges.size() && edges[e] == edges[e + 1]) throw Uncertain{};
      if (!std::binary_search(edges.begin(), edges.end(),
                              std::make_pair(edges[e].second, edges[e].first)))
        throw Uncertain{};
    }
    std::vector<int> local(m_points.size(), -1);
    int used = 0;
    for (const std::array<int, 3>& t : m_triangles)
      for (int p : t)
        if (local[p] < 0) local[p] = used++;
    out.vertices.resize(3, used);
    for (std::size_t p = 0; p < m_points.size(); ++p)
      if (local[p] >= 0) out.vertices.col(local[p]) = m_points[p];
    out.triangles.resize(3, static_cast<Eigen::Index>(m_triangles.size()));
    for (std::size_t t = 0; t < m_triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k)
        out.triangles(k, static_cast<Eigen::Index>(t)) = local[m_triangles[t][k]];
      const Eigen::Vector3d a = m_points[m_triangles[t][0]] - origin,
                            b = m_points[m_triangles[t][1]] - origin,
                            c = m_points[m_triangles[t][2]] - origin;
      out.volume += a.dot(b.cross(c)) / 6.0;
    }
    if (!(out.volume > 0)) throw Uncertain{};
    out.neighbour = m_neighbour;
    return out;
  }

 private:
  Eigen::Vector3d corner(int v) const {
    return {m_cell.vertices[3 * v], m_cell.vertices[3 * v + 1], m_cell.vertices[3 * v + 2]};
  }

  /// The index of the point `key`, made by `make` the first time it is asked for; `on` are the
  /// cell planes it lies on (-1 for none).
  template <class Make>
  int point(const Key& key, int on0, int on1, Make make) {
    const auto [it, fresh] = m_index.try_emplace(key, static_cast<int>(m_points.size()));
    if (fresh) {
      m_points.push_back(make());
      m_keys.push_back(key);
      m_on.push_back({on0, on1});
    }
    return it->second;
  }
  int point(const Key& key, int on0, int on1) {
    return point(key, on0, on1, [&]() -> Eigen::Vector3d {
      if (key[0] == kCorner) return corner(key[1]);
      return m_surface.vertices.col(key[1]);
    });
  }

  double raw_distance(const Eigen::Vector3d& p, int k) const {
    return m_planes[k].normal.dot(p) - m_planes[k].offset;
  }
  /// The signed distance of point p from plane k, where it is certain.
  double distance(int p, int k) const {
    const double d = raw_distance(m_points[p], k);
    if (std::abs(d) < m_tolerance) throw Uncertain{};
    return d;
  }

  /// Where the edge from polygon vertex a to b (distances da, db) crosses plane k: on a surface
  /// edge, from that edge's end points (in the order of their indices); on a cell plane j, from a
  /// and b, which only this triangle has.
  int crossing(int t, const PolygonVertex& a, const PolygonVertex& b, double da, double db, int k) {
    if (a.edge < 0) {
      const int e = -1 - a.edge;
      const int p = m_surface.triangles(e, t), q = m_surface.triangles((e + 1) % 3, t);
      const int lo = std::min(p, q), hi = std::max(p, q);
      return point({kEdgeAndPlane, lo, hi, k}, k, -1, [&]() -> Eigen::Vector3d {
        const Eigen::Vector3d x0 = m_surface.vertices.col(lo), x1 = m_surface.vertices.col(hi);
        const double d0 = raw_distance(x0, k), d1 = raw_distance(x1, k);
        if (!(d0 * d1 < 0)) throw Uncertain{};
        return x0 + d0 / (d0 - d1) * (x1 - x0);
      });
    }
    const int j = a.edge;
    return point(
        {kTriangleAndPlanes, t, std::min(j, k), std::max(j, k)}, j, k, [&]() -> Eigen::Vector3d {
          return m_points[a.point] + da / (da - db) * (m_points[b.point] - m_points[a.point]);
        });
  }

  /// Face k whole, on side s (1 inside the solid).
  void whole_face(int k, signed char s) {
    const std::vector<int>& v = m_corners[k];
    for (int corner_index : v) m_corner_side[corner_index] = s;
    if (!s) return;
    const int first = point({kCorner, v[0], 0, 0}, -1, -1);
    for (std::size_t m = 1; m + 1 < v.size(); ++m) {
      m_triangles.push_back(
          {first, point({kCorner, v[m], 0, 0}, -1, -1), point({kCorner, v[m + 1], 0, 0}, -1, -1)});
      m_neighbour.push_back(across_face(k));
    }
  }

  int across_face(int k) const {
    const int j = m_cell.neighbours[static_cast<std::size_t>(k)];
    return j >= 0 ? j : kSurfaceFace;
  }

  /// Face k, which the surface crosses: its boundary (split where the surface crosses its edges)
  /// and its curve in a constrained Delaunay triangulation on its plane; the regions on the
  /// left of the curve are inside.
  void crossed_face(int k) {
    const Eigen::Vector3d n = m_planes[k].normal;
    const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);  // u x w = n
    const std::vector<int>& corners = m_corners[k];
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    for (int v : corners) origin += corner(v);
    origin /= static_cast<double>(corners.size());

    Cdt cdt;
    std::map<int, Cdt::Vertex_handle> handle;
    const auto insert = [&](int p) {
      if (handle.count(p)) return;
      const Eigen::Vector3d q = m_points[p] - origin;
      const std::size_t before = cdt.number_of_vertices();
      Cdt::Vertex_handle h = cdt.insert(Kernel::Point_2(q.dot(u), q.dot(w)));
      if (cdt.number_of_vertices() != before + 1) throw Uncertain{};  // two points as one
      h->info() = p;
      handle[p] = h;
    };
    std::vector<int> corner_points;
    for (int v : corners) corner_points.push_back(point({kCorner, v, 0, 0}, -1, -1));
    for (int p : corner_points) insert(p);
    // The curve's end points on the cell's edges, by the face across each edge.
    std::map<int, std::vector<int>> on_edge;
    for (const auto& [a, b] : m_curve[k])
      for (int p : {a, b}) {
        insert(p);
        const std::array<int, 2>& on = m_on[p];
        if (on[1] >= 0) on_edge[on[0] == k ? on[1] : on[0]].push_back(p);
      }
    std::vector<std::pair<int, int>> boundary;
    std::size_t placed = 0;
    for (std::size_t m = 0; m < corners.size(); ++m) {
      const int a = corners[m], b = corners[(m + 1) % corners.size()];
      std::vector<int> chain{corner_points[m]};
      const auto across = m_face_of_edge.find({b, a});
      if (across == m_face_of_edge.end()) throw Uncertain{};
      const auto it = on_edge.find(across->second);
      if (it != on_edge.end()) {
        std::vector<int> mid = it->second;
        std::sort(mid.begin(), mid.end());
        mid.erase(std::unique(mid.begin(), mid.end()), mid.end());
        const Eigen::Vector3d xa = corner(a), along = corner(b) - xa;
        std::sort(mid.begin(), mid.end(), [&](int p, int q) {
          return (m_points[p] - xa).dot(along) < (m_points[q] - xa).dot(along);
        });
        chain.insert(chain.end(), mid.begin(), mid.end());
        placed += mid.size();
      }
      chain.push_back(corner_points[(m + 1) % corners.size()]);
      for (std::size_t e = 0; e + 1 < chain.size(); ++e) {
        cdt.insert_constraint(handle[chain[e]], handle[chain[e + 1]]);
        boundary.emplace_back(chain[e], chain[e + 1]);
      }
    }
    std::size_t ends = 0;
    for (auto& [face, points] : on_edge) {
      std::sort(points.begin(), points.end());
      ends += static_cast<std::size_t>(std::unique(points.begin(), points.end()) - points.begin());
    }
    if (placed != ends) throw Uncertain{};  // an end point on no edge between its two planes
    for (const auto& [a, b] : m_curve[k]) cdt.insert_constraint(handle[a], handle[b]);

    std::vector<std::pair<int, int>> curve = m_curve[k];
    std::sort(curve.begin(), curve.end());
    std::sort(boundary.begin(), boundary.end());
    const auto has = [](const std::vector<std::pair<int, int>>& edges, int a, int b) {
      return std::binary_search(edges.begin(), edges.end(), std::make_pair(a, b));
    };

    // Outside the face: reached from the infinite faces without crossing a constraint.
    constexpr int kUnseen = -2, kOutsideFace = -1;
    for (Cdt::Face_handle f : cdt.all_face_handles()) f->info() = kUnseen;
    std::vector<Cdt::Face_handle> stack;
    const auto flood = [&](Cdt::Face_handle start, int label, std::vector<Cdt::Face_handle>* seen) {
      start->info() = label;
      stack.assign(1, start);
      while (!stack.empty()) {
        Cdt::Face_handle f = stack.back();
        stack.pop_back();
        if (seen) seen->push_back(f);
        for (int e = 0; e < 3; ++e) {
          Cdt::Face_handle g = f->neighbor(e);
          if (f->is_constrained(e) || g->info() != kUnseen) continue;
          g->info() = label;
          stack.push_back(g);
        }
      }
    };
    for (Cdt::Face_handle f : cdt.all_face_handles())
      if (cdt.is_infinite(f) && f->info() == kUnseen) flood(f, kOutsideFace, nullptr);

    std::vector<Cdt::Face_handle> region;
    int label = 0;
    for (Cdt::Face_handle start : cdt.finite_face_handles()) {
      if (start->info() != kUnseen) continue;
      region.clear();
      flood(start, label++, &region);
      int in = 0, out = 0;
      for (Cdt::Face_handle f : region)
        for (int e = 0; e < 3; ++e) {
          if (!f->is_constrained(e)) continue;
          const int a = f->vertex(Cdt::ccw(e))->info(), b = f->vertex(Cdt::cw(e))->info();
          if (has(curve, a, b))
            ++in;
          else if (has(curve, b, a))
            ++out;
          else if (!has(boundary, a, b))
            throw Uncertain{};  // a constraint split by a point on it
        }
      if ((in > 0) == (out > 0)) throw Uncertain{};
      const signed char s = in > 0 ? 1 : 0;
      for (Cdt::Face_handle f : region)
        for (int m = 0; m < 3; ++m) {
          const int p = f->vertex(m)->info();
          if (m_keys[p][0] != kCorner) continue;
          signed char& c = m_corner_side[m_keys[p][1]];
          if (c != -1 && c != s) throw Uncertain{};
          c = s;
        }
      if (!s) continue;
      for (Cdt::Face_handle f : region) {
        m_triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
        m_neighbour.push_back(across_face(k));
      }
    }
  }

  const VoroCell& m_cell;
  const SurfaceMesh& m_surface;
  const double m_tolerance;
  std::vector<HalfSpace> m_planes;
  std::vector<std::vector<int>> m_corners;            ///< per face, counter-clockwise from outside
  std::map<std::pair<int, int>, int> m_face_of_edge;  ///< directed corner pair -> its face
  std::map<Key, int> m_index;
  std::vector<Key> m_keys;  ///< per point: how it was made
  std::vector<Eigen::Vector3d> m_points;
  std::vector<std::array<int, 2>> m_on;
  std::vector<std::array<int, 3>> m_triangles;
  std::vector<int> m_neighbour;
  std::vector<std::vector<std::pair<int, int>>>
      m_curve;                             ///< per face: directed as its part's edges
  std::vector<signed char> m_corner_side;  ///< per cell vertex: 1 inside, 0, -1 unknown
};

}  // namespace

std::optional<CellSurface> clip_to_surface_patch(const Eigen::Matrix3Xd& x, int i,
                                                 const VoroCell& c, const SolidRegion& solid,
                                                 double reach) {
  Eigen::Vector3d lo = x.col(i), hi = lo;
  for (std::size_t v = 0; v + 2 < c.vertices.size(); v += 3) {
    const Eigen::Vector3d p(c.vertices[v], c.vertices[v + 1], c.vertices[v + 2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-6 * (hi - lo).norm());
  try {
    CellClip clip(c, solid.surface(), 1e-9 * reach);
    for (int t : solid.triangles_meeting(lo - pad, hi + pad)) clip.clip_triangle(t);
    clip.face_parts(solid);
    return clip.result(x.col(i));
  } catch (const Uncertain&) {
    return std::nullopt;
  } catch (const Cdt::Intersection_of_constraints_exception&) {
    return std::nullopt;
  }
}

}  // namespace pbdwood
