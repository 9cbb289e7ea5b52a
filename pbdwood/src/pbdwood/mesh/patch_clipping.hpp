#pragma once
// One Voronoi cell cut to the solid by clipping, in floating point, where every decision it takes
// is certain: the fast path for the cells the surface crosses where it is not convex (a meshed
// curved surface almost everywhere), before CGAL's corefinement (cell_clipping.hpp).
//
// The cell C is convex: the half-spaces n_k . p <= d_k of its faces F_k. The solid near it is
// bounded by the patch P of surface triangles that meet C's bounding box, which holds every
// surface point in C. The boundary of C within the solid is
// - the patch within C: each triangle clipped by the planes of C (Sutherland and Hodgman), a
//   convex polygon, facing as the triangle does;
// - each face F_k within the solid: the clipped triangles' edges on the plane of F_k are the curve
//   where the surface crosses F_k, and F_k's part inside the solid lies on the left of that curve
//   reversed (seen from outside). A constrained Delaunay triangulation of F_k with its boundary
//   and the curve splits F_k into regions; each region takes its side from the curve edges around
//   it. A face the surface does not cross lies on the side of its corners, known from the faces
//   beside it, or else of its centroid (SolidRegion::inside).
//
// Exactness comes from two rules:
// - Every point is named by how it was made (a surface vertex; a surface edge and a cell plane; a
//   triangle and two cell planes, where the surface crosses a cell edge; a cell vertex), and
//   computed once from the original data: the triangles beside a surface edge share its points
//   bit for bit, so the pieces fit without welding by coordinates and make the same decisions.
// - A side is decided by the signed distance to a plane only when it is at least `tolerance`
//   (1e-9 reach), far above the rounding of the points (the cell's vertices sit within 1e-11 reach
//   of their planes, voro++'s tolerance). A point nearer than that, constraints that cross or a
//   surface that does not close refuse the cell: the caller then corefines it exactly.
#include <Eigen/Core>
#include <optional>

#include "pbdwood/mesh/cell_clipping.hpp"
#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"

namespace pbdwood {

/// Cell i (particle x_i of `positions`) within the solid, as a closed outward surface whose
/// triangles name the particle across them (kSurfaceFace on the solid's surface), or nothing
/// where a decision is uncertain (above).
std::optional<CellSurface> clip_to_surface_patch(const Eigen::Matrix3Xd& positions, int i,
                                                 const VoroCell& c, const SolidRegion& solid,
                                                 double reach);

}  // namespace pbdwood
