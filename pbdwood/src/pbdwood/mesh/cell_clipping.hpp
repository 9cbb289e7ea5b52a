#pragma once
// One Voronoi cell cut to the solid, as a closed triangle surface: the convex cell as voro++ gives
// it, or the cell intersected with the solid by CGAL's corefinement with the few surface
// triangles that meet it (voronoi_fracture_mesh.hpp assembles the cells).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "pbdwood/mesh/convex_patch.hpp"
#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"

namespace pbdwood {

/// One cell before assembly: its vertices (3 x v), triangles (3 x t, local indices, counter-
/// clockwise seen from outside) and the particle across each triangle (kSurfaceFace on the
/// solid's surface).
struct CellSurface {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi triangles;
  std::vector<int> neighbour;
  double volume = 0;  ///< [m^3]
};

/// voro++'s convex cell as triangles, each face a fan about its first vertex.
CellSurface convex_cell(const VoroCell& c);

/// Cell i (particle x_i of `positions`) intersected with the solid, from the surface triangles
/// that meet the cell's bounding box: PMP::corefine of the cell with that open patch inserts
/// their intersection curves into both. The patch's own boundary lies outside the box, so the
/// curves split the cell's surface into pieces wholly inside or outside the solid (one inside
/// test each, SolidRegion::inside) and the patch into pieces inside or outside the convex cell
/// (its face planes). The pieces kept share the curves' points exactly and are welded into one
/// surface. Returns nothing where that cannot be decided (a piece within 1e-9 reach of the
/// surface or of a cell face: coplanar faces) or the result is not closed; the caller then
/// corefines with a closed piece of the solid.
std::optional<CellSurface> cut_by_surface_patch(const Eigen::Matrix3Xd& positions, int i,
                                                const VoroCell& c, const SolidRegion& solid,
                                                double reach);

/// Cell i intersected with `closed`, a closed surface that holds all of the solid the cell can
/// meet (the whole surface, or the solid within a box about the cell), by CGAL's
/// corefine_and_compute_intersection. Throws std::runtime_error naming the particle if the result
/// is not a manifold surface.
CellSurface intersect_with_closed_surface(const Eigen::Matrix3Xd& positions, int i,
                                          const VoroCell& c, const SurfaceMesh& closed,
                                          double reach);

/// The particle across each triangle of a cell cut from cell i: the neighbour j whose bisector
/// plane holds the triangle's centroid (to 1e-8 reach), else kSurfaceFace.
int across_triangle(const Eigen::Matrix3Xd& positions, int i, const VoroCell& c,
                    const Eigen::Vector3d& centroid, double reach);

}  // namespace pbdwood
