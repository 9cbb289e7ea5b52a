#pragma once
// The planes that bound the solid within a box where the surface there is convex, so that a
// Voronoi cell is cut to the solid by planes (voro++'s nplane, exact and cheap) instead of by
// corefinement.
//
// Let B be a convex region (the cell), P the surface triangles that meet it, H_t the inner
// half-space of triangle t and Q the intersection of the H_t over P. If every vertex of every
// triangle of P lies in every H_t (the patch is convex, a stronger condition than convex edges)
// and a point s of B inside the solid lies strictly inside every H_t, then the solid within B is
// Q within B:
// - Q's interior within B is convex, holds s and meets no surface point (each triangle of P lies
//   on the boundary of Q), so it is inside the solid;
// - a point p of B inside the solid but outside some H_t would make the segment from just outside
//   t to p cross the surface in B at a point outside H_t, on a triangle of P with a vertex outside
//   H_t: excluded.
// Both use only that every triangle of P meets B and that every surface point in B lies on one.
#include <Eigen/Core>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood {

/// The half-space {p : normal . p <= offset}, normal a unit vector [m].
struct HalfSpace {
  Eigen::Vector3d normal;
  double offset;
};

/// How the solid's surface meets a box about a point inside the solid.
enum class SurfaceNear : unsigned char {
  none,    ///< no triangle meets the box: the box lies wholly inside or wholly outside the solid
  convex,  ///< the planes of the triangles meeting it bound the solid within it (see above)
  other,   ///< the surface there is not convex, or the point is not strictly inside its planes
};

/// The outward planes of the faces of a convex polyhedron given as voro++ gives a cell: vertices
/// x y z, x y z, ...; per face its vertex count k, then k vertex indices, clockwise seen from
/// outside.
std::vector<HalfSpace> convex_faces(const std::vector<double>& vertices,
                                    const std::vector<int>& face_vertices);

/// Classifies the surface of `solid` within a convex cell (its vertices and `cell_faces`, as
/// convex_faces gives them) seen from `site`, a point of the cell inside the solid. The triangles
/// considered are those that meet the cell (CGAL's box test on the cell's bounding box, then the
/// triangle clipped by the cell's faces, to 1e-9 of the box's diagonal). For
/// SurfaceNear::convex, `planes` holds their distinct planes; otherwise it is empty. Coplanarity
/// and the convexity test are decided to 1e-12 of the box's diagonal, far above the rounding of
/// coordinates given in metres: a concavity shallower than that is taken as flat, which moves a
/// cell's volume by at most that depth times its surface.
SurfaceNear surface_planes(const SolidRegion& solid, const Eigen::Vector3d& site,
                           const std::vector<double>& cell_vertices,
                           const std::vector<HalfSpace>& cell_faces,
                           std::vector<HalfSpace>& planes);

}  // namespace pbdwood
