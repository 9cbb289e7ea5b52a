#include "pbdwood/mesh/voronoi_fracture_mesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"

namespace pbdwood {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

namespace {

/// The partition's leaves are boxes no longer than this many reaches on any side: each piece of
/// the surface then spans about 10 reaches (the leaf and the cells reaching out of it). Larger
/// leaves make fewer pieces (each clips the whole surface) but larger corefinements per cell; 8
/// balances the two on scenes/tree-small.json (benchmarks/bench_prep.cpp).
constexpr double kLeafReaches = 8.0;

/// One cell before assembly: its vertices (3 x v), triangles (3 x t, local indices) and the
/// particle across each triangle.
struct CellSurface {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi triangles;
  std::vector<int> neighbour;
  double volume = 0;
};

/// The triangles (3 x F, indices into the 3 x V vertices) of a closed, consistently oriented
/// surface (a checked surface, or a convex cell) as a CGAL mesh, faces in order.
Mesh to_cgal(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles) {
  Mesh m;
  std::vector<Mesh::Vertex_index> v(static_cast<std::size_t>(vertices.cols()));
  for (Eigen::Index i = 0; i < vertices.cols(); ++i)
    v[i] = m.add_vertex(Point(vertices(0, i), vertices(1, i), vertices(2, i)));
  for (Eigen::Index t = 0; t < triangles.cols(); ++t)
    m.add_face(v[triangles(0, t)], v[triangles(1, t)], v[triangles(2, t)]);
  return m;
}
Mesh to_cgal(const SurfaceMesh& s) { return to_cgal(s.vertices, s.triangles); }

/// The particle across a wall of the container or the reach cube: none (it bounds the cell only
/// where no material is).
int across(int voro_neighbour) { return voro_neighbour >= 0 ? voro_neighbour : kSurfaceFace; }

/// voro++'s convex cell as triangles: each face a fan about its first vertex, turned to run
/// counter-clockwise seen from outside (voro++ lists a face's vertices clockwise seen from
/// outside).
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

Mesh to_cgal(const CellSurface& s) { return to_cgal(s.vertices, s.triangles); }

/// The leaves of a binary space partition of the particles that need clipping: boxes and the
/// particles in each.
struct Leaves {
  std::vector<Eigen::Vector3d> lo, hi;
  std::vector<int> leaf_of;  ///< per particle, -1 for the particles not partitioned
};

/// Halves [lo, hi] along its longest side until it is no longer than kLeafReaches reaches, keeping
/// the halves that hold some of the particles `ids`.
void partition(const Eigen::Matrix3Xd& x, Eigen::Vector3d lo, Eigen::Vector3d hi,
               std::vector<int> ids, double reach, Leaves& out) {
  if (ids.empty()) return;
  Eigen::Index axis;
  const double longest = (hi - lo).maxCoeff(&axis);
  if (longest <= kLeafReaches * reach) {
    const int leaf = static_cast<int>(out.lo.size());
    for (int i : ids) out.leaf_of[i] = leaf;
    out.lo.push_back(lo);
    out.hi.push_back(hi);
    return;
  }
  const double mid = 0.5 * (lo[axis] + hi[axis]);
  std::vector<int> below, above;
  for (int i : ids) (x(axis, i) < mid ? below : above).push_back(i);
  Eigen::Vector3d split_hi = hi, split_lo = lo;
  split_hi[axis] = mid;
  split_lo[axis] = mid;
  partition(x, lo, split_hi, std::move(below), reach, out);
  partition(x, split_lo, hi, std::move(above), reach, out);
}

/// The solid within the box [lo, hi] widened by `pad`, as a closed surface: the whole surface
/// clipped by the box (PMP::clip with clip_volume). Always from the original surface, whose points
/// are all exact input: clipping a clipped piece again would cut triangles whose rounded
/// constructed points exact predicates may find inconsistent.
Mesh piece_of(const Mesh& surface, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              double pad) {
  Mesh piece = surface;
  const Kernel::Iso_cuboid_3 box(Point(lo.x() - pad, lo.y() - pad, lo.z() - pad),
                                 Point(hi.x() + pad, hi.y() + pad, hi.z() + pad));
  PMP::clip(piece, box, CGAL::parameters::clip_volume(true));
  return piece;
}

/// Cell i intersected with its piece of the solid. Each triangle of the result lies on a face of
/// the convex cell (the bisector plane of i and the neighbour across it) or on the solid's surface.
CellSurface clipped_cell(const Eigen::Matrix3Xd& x, int i, const VoroCell& c, const Mesh& piece,
                         double reach) {
  Mesh cell = to_cgal(convex_cell(c));
  Mesh solid = piece;
  Mesh result;
  if (!PMP::corefine_and_compute_intersection(cell, solid, result))
    throw std::runtime_error("Voronoi fracture mesh: the cell of particle " + std::to_string(i) +
                             " intersected with the solid is not a manifold surface");
  result.collect_garbage();
  CellSurface s;
  s.vertices.resize(3, static_cast<Eigen::Index>(result.number_of_vertices()));
  for (Mesh::Vertex_index v : result.vertices()) {
    const Point& p = result.point(v);
    s.vertices.col(static_cast<Eigen::Index>(v.idx())) = Eigen::Vector3d(p.x(), p.y(), p.z());
  }
  s.triangles.resize(3, static_cast<Eigen::Index>(result.number_of_faces()));
  // A triangle on the bisector of i and j: its centroid c has n . (c - m) = 0, n the unit normal
  // (x_j - x_i) / |x_j - x_i|, m the midpoint; up to the rounding of the corefinement's
  // constructions, far below 1e-8 of the cell's size.
  const double tolerance = 1e-8 * reach;
  Eigen::Index t = 0;
  for (Mesh::Face_index f : result.faces()) {
    int k = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(result.halfedge(f), result)) {
      s.triangles(k++, t) = static_cast<int>(v.idx());
      centroid += s.vertices.col(static_cast<Eigen::Index>(v.idx())) / 3.0;
    }
    int neighbour = kSurfaceFace;
    double nearest = tolerance;
    for (int j : c.neighbours) {
      if (j < 0) continue;
      const Eigen::Vector3d n = (x.col(j) - x.col(i)).normalized();
      const double d = std::abs(n.dot(centroid - 0.5 * (x.col(i) + x.col(j))));
      if (d <= nearest) {
        nearest = d;
        neighbour = j;
      }
    }
    s.neighbour.push_back(neighbour);
    ++t;
  }
  s.volume = PMP::volume(result);
  return s;
}

}  // namespace

FractureMesh voronoi_fracture_mesh(const Eigen::Matrix3Xd& x, const SurfaceMesh& surface,
                                   double reach, PlaneCuts cuts) {
  const int n = static_cast<int>(x.cols());
  const SolidRegion solid(surface);
  const std::vector<VoroCell> cells = voro_cells(x, solid, reach, cuts);
  // Only the cells the surface crosses where it is not convex need corefinement.
  std::vector<char> clip(n, 0);
  for (int i = 0; i < n; ++i) clip[i] = cells[i].fit == CellFit::crossed;

  // The pieces of the surface, one per leaf: a cell lies within `reach` of its particle (the
  // reach cube), so its leaf's box widened by 1.01 reach holds all of the solid it can meet, with
  // the box's faces off the cell.
  Leaves leaves;
  leaves.leaf_of.assign(n, -1);
  {
    std::vector<int> ids;
    for (int i = 0; i < n; ++i)
      if (clip[i]) ids.push_back(i);
    if (!ids.empty()) {
      Eigen::Vector3d lo = x.col(ids[0]), hi = lo;
      for (int i : ids) {
        lo = lo.cwiseMin(x.col(i));
        hi = hi.cwiseMax(x.col(i));
      }
      partition(x, lo, hi, std::move(ids), reach, leaves);
    }
  }
  const Mesh whole = to_cgal(surface);
  std::vector<Mesh> pieces(leaves.lo.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < pieces.size(); ++k)
    pieces[k] = piece_of(whole, leaves.lo[k], leaves.hi[k], 1.01 * reach);

  std::vector<CellSurface> out(n);
  std::string error;
#pragma omp parallel for schedule(dynamic, 8)
  for (int i = 0; i < n; ++i) {
    try {
      out[i] = clip[i] ? clipped_cell(x, i, cells[i], pieces[leaves.leaf_of[i]], reach)
                       : convex_cell(cells[i]);
    } catch (const std::exception& e) {
#pragma omp critical(fracture_mesh_error)
      if (error.empty()) error = e.what();
    } catch (...) {  // CGAL's triangulation exceptions are not std::exceptions
#pragma omp critical(fracture_mesh_error)
      if (error.empty())
        error = "Voronoi fracture mesh: CGAL failed to intersect the cell of particle " +
                std::to_string(i) + " with the solid";
    }
  }
  if (!error.empty()) throw std::runtime_error(error);

  FractureMesh m;
  m.vertex_offsets.assign(n + 1, 0);
  m.triangle_offsets.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    m.vertex_offsets[i + 1] = m.vertex_offsets[i] + static_cast<int>(out[i].vertices.cols());
    m.triangle_offsets[i + 1] = m.triangle_offsets[i] + static_cast<int>(out[i].triangles.cols());
  }
  m.rest_vertices.resize(3, m.vertex_offsets[n]);
  m.triangles.resize(3, m.triangle_offsets[n]);
  m.triangle_cell.resize(m.triangle_offsets[n]);
  m.triangle_neighbour.resize(m.triangle_offsets[n]);
  m.volume.resize(n);
  m.clipped.resize(n);
  for (int i = 0; i < n; ++i) {
    const CellSurface& s = out[i];
    const int v0 = m.vertex_offsets[i], t0 = m.triangle_offsets[i];
    m.rest_vertices.middleCols(v0, s.vertices.cols()) = s.vertices;
    m.triangles.middleCols(t0, s.triangles.cols()) = s.triangles.array() + v0;
    for (Eigen::Index t = 0; t < s.triangles.cols(); ++t) {
      m.triangle_cell[t0 + t] = i;
      m.triangle_neighbour[t0 + t] = s.neighbour[static_cast<std::size_t>(t)];
    }
    m.volume[i] = s.volume;
    m.clipped[i] = cells[i].fit != CellFit::inside;
  }
  return m;
}

FractureMesh scene_fracture_mesh(const wood::Scene& scene, const Numerics& numerics,
                                 const Model& model, const SurfaceMesh& surface) {
  // Lattice: a point of the box is within half a cell diagonal of its site, which jitter moves by
  // less than another half (jitter < 0.5 spacing per axis); two diagonals leave room for the sites
  // a rotated lattice drops outside the box.
  const double reach = needs_sampling(scene) ? FibreSamplingRule::reach * numerics.spacing_m
                                             : 2 * model.cell_size.norm();
  return voronoi_fracture_mesh(model.particles.rest_x, surface, reach);
}

CellCheck check_cell(const FractureMesh& mesh, int cell) {
  SurfaceMesh s;
  const int v0 = mesh.vertex_offsets[cell], t0 = mesh.triangle_offsets[cell];
  s.vertices = mesh.rest_vertices.middleCols(v0, mesh.vertex_offsets[cell + 1] - v0);
  s.triangles = mesh.triangles.middleCols(t0, mesh.triangle_offsets[cell + 1] - t0).array() - v0;
  const Mesh m = to_cgal(s);
  CellCheck c;
  c.closed =
      CGAL::is_closed(m) && m.number_of_faces() == static_cast<std::size_t>(s.triangles.cols());
  c.volume = c.closed ? PMP::volume(m) : 0.0;
  return c;
}

FractureMeshStatistics fracture_mesh_statistics(const FractureMesh& mesh,
                                                const SurfaceMesh& surface) {
  FractureMeshStatistics s;
  s.cells = mesh.cells();
  for (int i = 0; i < mesh.cells(); ++i) {
    s.clipped_cells += mesh.clipped[i];
    s.cell_volume_m3 += mesh.volume[i];
  }
  int closed = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : closed)
  for (int i = 0; i < mesh.cells(); ++i) {
    const CellCheck c = check_cell(mesh, i);
    closed += c.closed && c.volume > 0;
  }
  s.closed_cells = closed;
  s.solid_volume_m3 = PMP::volume(to_cgal(surface));
  return s;
}

}  // namespace pbdwood
