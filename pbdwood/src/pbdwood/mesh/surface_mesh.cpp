#include "pbdwood/mesh/surface_mesh.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/STL.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "pbdwood/mesh/cgal_mesh.hpp"
#include "pbdwood/mesh/gmsh_surface.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

namespace {

std::string show(const Eigen::Vector3d& x) {
  std::ostringstream s;
  s << '(' << x.x() << ", " << x.y() << ", " << x.z() << ")";
  return s.str();
}

[[noreturn]] void reject(const std::string& where, const std::string& problem, std::size_t count,
                         const std::string& what, const std::string& example) {
  throw wood::SceneError(where + ": " + problem + ": " + std::to_string(count) + " " + what +
                         ", e.g. " + example);
}

SurfaceMesh from_soup(const std::vector<Point>& points,
                      const std::vector<std::vector<std::size_t>>& polygons, double scale,
                      const std::string& field) {
  SurfaceMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    m.vertices.col(static_cast<Eigen::Index>(i)) =
        scale * Eigen::Vector3d(points[i].x(), points[i].y(), points[i].z());
  m.triangles.resize(3, static_cast<Eigen::Index>(polygons.size()));
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    if (polygons[f].size() != 3)
      throw wood::SceneError(field + ": face " + std::to_string(f) + " has " +
                             std::to_string(polygons[f].size()) +
                             " vertices; the surface must be triangulated");
    for (int k = 0; k < 3; ++k) {
      if (polygons[f][k] >= points.size())
        throw wood::SceneError(field + ": face " + std::to_string(f) + " names vertex " +
                               std::to_string(polygons[f][k]) + " of " +
                               std::to_string(points.size()));
      m.triangles(k, static_cast<Eigen::Index>(f)) = static_cast<int>(polygons[f][k]);
    }
  }
  return m;
}

std::string describe_edge(const SurfaceMesh& s, int a, int b) {
  return "the edge " + show(s.vertices.col(a)) + " - " + show(s.vertices.col(b));
}

std::string describe_face(const SurfaceMesh& s, Eigen::Index f) {
  return "face " + std::to_string(f) + " " + show(s.vertices.col(s.triangles(0, f))) + " " +
         show(s.vertices.col(s.triangles(1, f))) + " " + show(s.vertices.col(s.triangles(2, f)));
}

void check_degenerate(const SurfaceMesh& s, const std::string& where) {
  std::size_t count = 0;
  Eigen::Index first = -1;
  for (Eigen::Index f = 0; f < s.triangles.cols(); ++f) {
    const auto p = [&](int k) {
      const auto x = s.vertices.col(s.triangles(k, f));
      return Point(x.x(), x.y(), x.z());
    };
    if (CGAL::collinear(p(0), p(1), p(2))) {
      if (count++ == 0) first = f;
    }
  }
  if (count)
    reject(where, "degenerate triangles (zero area)", count, "faces", describe_face(s, first));
}

/// Counts, per undirected edge, the triangles that use it in each direction, and rejects boundary
/// edges, edges of more than two triangles, and edges two triangles traverse the same way.
void check_edges(const SurfaceMesh& s, const std::string& where) {
  struct Use {
    int forward = 0, backward = 0;  // traversals a -> b and b -> a of the edge (a < b)
  };
  std::map<std::pair<int, int>, Use> edges;
  for (Eigen::Index f = 0; f < s.triangles.cols(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles(k, f), b = s.triangles((k + 1) % 3, f);
      Use& u = edges[{std::min(a, b), std::max(a, b)}];
      (a < b ? u.forward : u.backward)++;
    }
  std::size_t boundary = 0, non_manifold = 0, flipped = 0;
  std::pair<int, int> e_boundary, e_non_manifold, e_flipped;
  for (const auto& [e, u] : edges) {
    const int n = u.forward + u.backward;
    if (n == 1 && boundary++ == 0) e_boundary = e;
    if (n > 2 && non_manifold++ == 0) e_non_manifold = e;
    if (n == 2 && u.forward != 1 && flipped++ == 0) e_flipped = e;
  }
  if (boundary)
    reject(where, "not closed: boundary edges (of one triangle only)", boundary, "edges",
           describe_edge(s, e_boundary.first, e_boundary.second));
  if (non_manifold)
    reject(where, "not manifold: edges of more than two triangles", non_manifold, "edges",
           describe_edge(s, e_non_manifold.first, e_non_manifold.second));
  if (flipped)
    reject(where,
           "inconsistently oriented: neighbouring triangles traverse their shared edge the same "
           "way",
           flipped, "edges", describe_edge(s, e_flipped.first, e_flipped.second));
}

/// On a closed surface whose edges are manifold, a vertex is manifold when its triangles form a
/// single fan: walking from triangle to triangle across the edges at the vertex visits them all.
void check_vertex_fans(const SurfaceMesh& s, const std::string& where) {
  const Eigen::Index nv = s.vertices.cols();
  std::vector<std::vector<Eigen::Index>> faces_at(nv);
  for (Eigen::Index f = 0; f < s.triangles.cols(); ++f)
    for (int k = 0; k < 3; ++k) faces_at[s.triangles(k, f)].push_back(f);
  std::size_t count = 0;
  Eigen::Index first = -1;
  for (Eigen::Index v = 0; v < nv; ++v) {
    const auto& fs = faces_at[v];
    if (fs.empty()) continue;
    // Each triangle at v has two edges at v, to the vertices `other`; fans join through them.
    std::vector<int> component(fs.size(), -1);
    std::map<int, std::vector<std::size_t>> by_other;
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (int k = 0; k < 3; ++k)
        if (s.triangles(k, fs[i]) != v) by_other[s.triangles(k, fs[i])].push_back(i);
    int components = 0;
    for (std::size_t start = 0; start < fs.size(); ++start) {
      if (component[start] >= 0) continue;
      std::vector<std::size_t> stack{start};
      component[start] = components;
      while (!stack.empty()) {
        const std::size_t i = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k) {
          const int o = s.triangles(k, fs[i]);
          if (o == v) continue;
          for (std::size_t j : by_other[o])
            if (component[j] < 0) {
              component[j] = components;
              stack.push_back(j);
            }
        }
      }
      ++components;
    }
    if (components > 1 && count++ == 0) first = v;
  }
  if (count)
    reject(where, "not manifold: vertices where separate parts of the surface touch", count,
           "vertices", "the vertex " + show(s.vertices.col(first)));
}

}  // namespace

SurfaceMesh read_surface_mesh(const std::filesystem::path& file, double scale,
                              const std::string& field) {
  const std::string where = field + ": " + file.string();
  if (!(scale > 0)) throw wood::SceneError(field + ": scale must be positive");
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  std::map<std::string, std::vector<int>> groups;
  if (ext == ".msh") {
    GmshTriangles t = read_gmsh_triangles(file, where);
    groups = std::move(t.groups);
    for (Eigen::Index i = 0; i < t.vertices.cols(); ++i)
      points.emplace_back(t.vertices(0, i), t.vertices(1, i), t.vertices(2, i));
    for (Eigen::Index f = 0; f < t.triangles.cols(); ++f)
      polygons.push_back({static_cast<std::size_t>(t.triangles(0, f)),
                          static_cast<std::size_t>(t.triangles(1, f)),
                          static_cast<std::size_t>(t.triangles(2, f))});
  } else if (ext == ".stl" || ext == ".obj" || ext == ".off" || ext == ".ply") {
    const bool read = CGAL::IO::read_polygon_soup(file.string(), points, polygons,
                                                  CGAL::parameters::verbose(false));
    if (!read && !points.empty() && polygons.empty())
      throw wood::SceneError(where + ": holds no triangles");
    if (!read)
      throw wood::SceneError(where + ": cannot be read as " + ext.substr(1) +
                             " (a triangle surface)");
  } else {
    throw wood::SceneError(where + ": unknown surface format \"" + ext +
                           "\": use .stl, .obj, .off, .ply or .msh");
  }
  if (polygons.empty()) throw wood::SceneError(where + ": holds no triangles");
  PMP::merge_duplicate_points_in_polygon_soup(points, polygons);  // keeps the polygons' order
  SurfaceMesh mesh = from_soup(points, polygons, scale, where);
  mesh.face_groups = std::move(groups);
  return mesh;
}

void write_surface_stl(const SurfaceMesh& s, const std::filesystem::path& file) {
  std::vector<Point> points;
  std::vector<std::array<std::size_t, 3>> triangles;
  for (Eigen::Index i = 0; i < s.vertices.cols(); ++i)
    points.emplace_back(s.vertices(0, i), s.vertices(1, i), s.vertices(2, i));
  for (Eigen::Index f = 0; f < s.triangles.cols(); ++f)
    triangles.push_back({static_cast<std::size_t>(s.triangles(0, f)),
                         static_cast<std::size_t>(s.triangles(1, f)),
                         static_cast<std::size_t>(s.triangles(2, f))});
  if (!CGAL::IO::write_STL(file.string(), points, triangles,
                           CGAL::parameters::use_binary_mode(false).stream_precision(17)))
    throw std::runtime_error(file.string() + ": cannot write");
}

SurfaceMesh box_surface(const Eigen::Vector3d& size, const Eigen::Vector3d& lo) {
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

SurfaceMesh box_without(const Eigen::Vector3d& size, const std::vector<wood::Box>& cutouts) {
  auto to_mesh = [](const SurfaceMesh& s) {
    Mesh m;
    std::vector<Mesh::Vertex_index> v;
    for (Eigen::Index i = 0; i < s.vertices.cols(); ++i)
      v.push_back(m.add_vertex(Point(s.vertices(0, i), s.vertices(1, i), s.vertices(2, i))));
    for (Eigen::Index t = 0; t < s.triangles.cols(); ++t)
      m.add_face(v[s.triangles(0, t)], v[s.triangles(1, t)], v[s.triangles(2, t)]);
    return m;
  };
  Mesh solid = to_mesh(box_surface(size));
  for (const wood::Box& b : cutouts) {
    Mesh hole = to_mesh(box_surface(b.hi - b.lo, b.lo));
    Mesh difference;
    if (!PMP::corefine_and_compute_difference(solid, hole, difference))
      throw std::runtime_error("box_without: the box minus a cutout is not a manifold surface");
    solid = std::move(difference);
  }
  return from_cgal(std::move(solid));
}

void orient_outward(SurfaceMesh& s) {
  std::vector<Point> points;
  for (Eigen::Index i = 0; i < s.vertices.cols(); ++i)
    points.emplace_back(s.vertices(0, i), s.vertices(1, i), s.vertices(2, i));
  std::vector<std::vector<std::size_t>> faces(s.triangles.cols());
  for (Eigen::Index f = 0; f < s.triangles.cols(); ++f)
    for (int k = 0; k < 3; ++k) faces[f].push_back(static_cast<std::size_t>(s.triangles(k, f)));
  const std::size_t n_points = points.size();
  PMP::orient_polygon_soup(points, faces);
  // orient_polygon_soup duplicates the points of non-manifold vertices; a generated surface has
  // none, and check_closed_surface would find them if it did.
  if (points.size() != n_points || !PMP::is_polygon_soup_a_polygon_mesh(faces)) return;
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, faces, mesh);
  if (!CGAL::is_closed(mesh)) return;
  PMP::orient_to_bound_a_volume(mesh);
  // Faces keep their indices through the conversion: read the orientation back per face.
  Eigen::Index f = 0;
  for (const Mesh::Face_index face : mesh.faces()) {
    int k = 0;
    for (const Mesh::Vertex_index v : vertices_around_face(mesh.halfedge(face), mesh))
      s.triangles(k++, f) = static_cast<int>(static_cast<std::size_t>(v));
    ++f;
  }
}

void check_closed_surface(const SurfaceMesh& s, const std::string& where) {
  if (s.triangles.cols() < 4)
    throw wood::SceneError(where + ": fewer than 4 triangles cannot close a volume");
  check_degenerate(s, where);
  check_edges(s, where);
  check_vertex_fans(s, where);
  const Mesh mesh = to_cgal(s);
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  PMP::self_intersections(mesh, std::back_inserter(pairs));
  if (!pairs.empty())
    reject(where, "self-intersecting", pairs.size(), "pairs of triangles",
           "face " + std::to_string(std::size_t(pairs[0].first)) + " and face " +
               std::to_string(std::size_t(pairs[0].second)));
  if (!PMP::is_outward_oriented(mesh)) {
    std::ostringstream v;
    v << PMP::volume(mesh);
    throw wood::SceneError(where + ": inverted: the triangles face inward (signed volume " +
                           v.str() + " m^3); reverse their vertex order");
  }
}

/// A grid over the bounding box whose cells the surface does not touch are classified once,
/// inside or outside, by the parity of the surface crossings along rays through the cell
/// centres (one ray per column along x): an inside test there is a lookup. Cells the surface's
/// triangles may touch (their bounding boxes), and whole columns whose ray grazed an edge or lay
/// in a triangle's plane, are left to the exact test.
struct InsideGrid {
  enum : unsigned char { outside = 0, inside = 1, exact = 2 };
  Eigen::Vector3d lo;
  double cell = 1;
  Eigen::Vector3i n = Eigen::Vector3i::Zero();
  std::vector<unsigned char> state;

  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * n[1] + j) * n[0] + i;
  }
  /// outside, inside or exact for the point x.
  unsigned char at(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d u = (x - lo) / cell;
    if ((u.array() < 0).any()) return outside;
    const int i = static_cast<int>(u.x()), j = static_cast<int>(u.y()), k = static_cast<int>(u.z());
    if (i >= n[0] || j >= n[1] || k >= n[2]) return outside;
    return state[index(i, j, k)];
  }
};

template <class Tree>
InsideGrid make_inside_grid(const SurfaceMesh& s, const Tree& tree) {
  InsideGrid g;
  const Eigen::Vector3d lo = s.vertices.rowwise().minCoeff(), hi = s.vertices.rowwise().maxCoeff();
  // About 16 million cells, 16 MB: fine enough that the cells the surface touches are a small
  // part of a branch a few centimetres across, with rays (one per column) still cast in a
  // fraction of a second.
  const Eigen::Vector3d size = (hi - lo).cwiseMax(1e-12 * (hi - lo).norm());
  g.cell = std::cbrt(size.prod() / 1.6e7);
  g.lo = lo - Eigen::Vector3d::Constant(g.cell);
  for (int a = 0; a < 3; ++a) g.n[a] = static_cast<int>(std::ceil(size[a] / g.cell)) + 2;
  g.state.assign(static_cast<std::size_t>(g.n.prod()), InsideGrid::outside);
  using Ray = Kernel::Ray_3;
  using Hit = typename Tree::template Intersection_and_primitive_id<Ray>::Type;
  std::vector<std::optional<Hit>> hits;
  std::vector<double> crossings;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j) {
      const double y = g.lo.y() + (j + 0.5) * g.cell, z = g.lo.z() + (k + 0.5) * g.cell;
      hits.clear();
      crossings.clear();
      tree.all_intersections(Ray(Point(g.lo.x(), y, z), Point(g.lo.x() + 1, y, z)),
                             std::back_inserter(hits));
      bool clean = true;
      for (const auto& h : hits) {
        const Point* p = h ? boost::get<Point>(&h->first) : nullptr;
        if (!p) {
          clean = false;
          break;
        }
        crossings.push_back(p->x());
      }
      std::sort(crossings.begin(), crossings.end());
      // A ray through an edge or a vertex meets two or more triangles at one point.
      for (std::size_t c = 1; clean && c < crossings.size(); ++c)
        if (crossings[c] - crossings[c - 1] <= 1e-12 * g.cell) clean = false;
      clean = clean && crossings.size() % 2 == 0;
      std::size_t passed = 0;
      for (int i = 0; i < g.n[0]; ++i) {
        const double x = g.lo.x() + (i + 0.5) * g.cell;
        while (passed < crossings.size() && crossings[passed] < x) ++passed;
        g.state[g.index(i, j, k)] =
            !clean ? InsideGrid::exact : (passed % 2 ? InsideGrid::inside : InsideGrid::outside);
      }
    }
  for (Eigen::Index f = 0; f < s.triangles.cols(); ++f) {
    Eigen::Vector3d a = s.vertices.col(s.triangles(0, f)), b = a;
    for (int v = 1; v < 3; ++v) {
      a = a.cwiseMin(s.vertices.col(s.triangles(v, f)));
      b = b.cwiseMax(s.vertices.col(s.triangles(v, f)));
    }
    const Eigen::Vector3i c0 = ((a - g.lo) / g.cell).array().floor().cast<int>().max(0).matrix();
    const Eigen::Vector3i c1 =
        ((b - g.lo) / g.cell).array().floor().cast<int>().min(g.n.array() - 1).matrix();
    for (int k = c0.z(); k <= c1.z(); ++k)
      for (int j = c0.y(); j <= c1.y(); ++j)
        for (int i = c0.x(); i <= c1.x(); ++i) g.state[g.index(i, j, k)] = InsideGrid::exact;
  }
  return g;
}

struct SolidRegion::Impl {
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  SurfaceMesh surface;
  Mesh mesh;
  Tree tree;
  using Side = CGAL::Side_of_triangle_mesh<Mesh, Kernel, CGAL::Default, Tree>;
  std::unique_ptr<Side> side;
  InsideGrid grid;
  double volume = 0;
  Eigen::Vector3d lo, hi;
};

SolidRegion::SolidRegion(const SurfaceMesh& s) : m_impl(std::make_unique<Impl>()) {
  Impl& d = *m_impl;
  d.surface = s;
  d.mesh = to_cgal(s);
  d.tree.insert(faces(d.mesh).first, faces(d.mesh).second, d.mesh);
  d.tree.build();
  d.tree.accelerate_distance_queries();
  d.side = std::make_unique<Impl::Side>(d.tree);
  // The tree builds its distance-query search structure on the first query: build it here, so
  // that concurrent queries only read.
  d.tree.squared_distance(Point(0, 0, 0));
  d.grid = make_inside_grid(s, d.tree);
  d.volume = PMP::volume(d.mesh);
  d.lo = s.vertices.rowwise().minCoeff();
  d.hi = s.vertices.rowwise().maxCoeff();
}

SolidRegion::~SolidRegion() = default;
SolidRegion::SolidRegion(SolidRegion&&) noexcept = default;
SolidRegion& SolidRegion::operator=(SolidRegion&&) noexcept = default;

bool SolidRegion::inside(const Eigen::Vector3d& x) const {
  const unsigned char cell = m_impl->grid.at(x);
  if (cell != InsideGrid::exact) return cell == InsideGrid::inside;
  return (*m_impl->side)(Point(x.x(), x.y(), x.z())) == CGAL::ON_BOUNDED_SIDE;
}

double SolidRegion::distance_to_surface(const Eigen::Vector3d& x) const {
  return std::sqrt(m_impl->tree.squared_distance(Point(x.x(), x.y(), x.z())));
}

std::vector<int> SolidRegion::triangles_meeting(const Eigen::Vector3d& lo,
                                                const Eigen::Vector3d& hi) const {
  std::vector<Mesh::Face_index> faces;
  m_impl->tree.all_intersected_primitives(
      CGAL::Bbox_3(lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()), std::back_inserter(faces));
  // The CGAL mesh holds the triangles in the surface's order (to_cgal).
  std::vector<int> out(faces.size());
  for (std::size_t k = 0; k < faces.size(); ++k) out[k] = static_cast<int>(faces[k].idx());
  std::sort(out.begin(), out.end());
  return out;
}

const SurfaceMesh& SolidRegion::surface() const { return m_impl->surface; }
double SolidRegion::volume() const { return m_impl->volume; }
Eigen::Vector3d SolidRegion::lower() const { return m_impl->lo; }
Eigen::Vector3d SolidRegion::upper() const { return m_impl->hi; }

}  // namespace pbdwood
