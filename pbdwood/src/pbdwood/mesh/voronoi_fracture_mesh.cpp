#include "pbdwood/mesh/voronoi_fracture_mesh.hpp"

#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbdwood/mesh/cell_clipping.hpp"
#include "pbdwood/mesh/cgal_mesh.hpp"
#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/patch_clipping.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"

namespace pbdwood {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CgalKernel;
using Point = CgalPoint;
using Mesh = CgalMesh;

namespace {

/// The partition's leaves are boxes no longer than this many reaches on any side: each piece of
/// the surface then spans about 10 reaches (the leaf and the cells reaching out of it). Larger
/// leaves make fewer pieces (each clips the whole surface) but larger corefinements per cell.
/// Only the cells that cut_by_surface_patch leaves undecided need a piece (none or a few per
/// scene), so few leaves are wanted.
constexpr double kLeafReaches = 8.0;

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
SurfaceMesh piece_of(const Mesh& surface, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                     double pad) {
  Mesh piece = surface;
  const Kernel::Iso_cuboid_3 box(Point(lo.x() - pad, lo.y() - pad, lo.z() - pad),
                                 Point(hi.x() + pad, hi.y() + pad, hi.z() + pad));
  PMP::clip(piece, box, CGAL::parameters::clip_volume(true));
  return from_cgal(std::move(piece));
}

}  // namespace

FractureMesh voronoi_fracture_mesh(const Eigen::Matrix3Xd& x, const SurfaceMesh& surface,
                                   double reach, PlaneCuts cuts) {
  const int n = static_cast<int>(x.cols());
  const SolidRegion solid(surface);
  const std::vector<VoroCell> cells = voro_cells(x, solid, reach, cuts);
  // The cells the surface crosses where it is not convex are corefined with the surface
  // triangles that meet them; only those that cannot be decided so (coplanar faces) are
  // corefined with a closed piece of the solid.
  std::vector<CellSurface> out(n);
  std::vector<char> clip(n, 0);
#pragma omp parallel for schedule(dynamic, 16)
  for (int i = 0; i < n; ++i) {
    if (cells[i].fit != CellFit::crossed) {
      out[i] = convex_cell(cells[i]);
      continue;
    }
    std::optional<CellSurface> cut = clip_to_surface_patch(x, i, cells[i], solid, reach);
    try {
      if (!cut) cut = cut_by_surface_patch(x, i, cells[i], solid, reach);
    } catch (...) {  // a CGAL failure on the patch: the closed piece below decides
    }
    if (cut)
      out[i] = std::move(*cut);
    else
      clip[i] = 1;
  }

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
  std::vector<SurfaceMesh> pieces(leaves.lo.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < pieces.size(); ++k)
    pieces[k] = piece_of(whole, leaves.lo[k], leaves.hi[k], 1.01 * reach);

  std::string error;
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    if (!clip[i]) continue;
    try {
      out[i] = intersect_with_closed_surface(x, i, cells[i], pieces[leaves.leaf_of[i]], reach);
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
