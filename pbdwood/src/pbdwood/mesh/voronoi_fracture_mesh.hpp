#pragma once
// Builds the Voronoi fracture mesh (model/fracture_mesh.hpp): every particle's voro++ cell, cut
// to the solid.
//
// voro_cells (voronoi_cells.hpp) leaves a cell whole where no surface triangle meets it, and cuts
// it by the planes of the surface it meets where that patch is convex (convex_patch.hpp: exact,
// all of a box's or a prism's boundary). The cells the surface crosses where it is not convex (a
// fork's crotch, a notch's edges, and most of a meshed curved surface, whose triangulation is not
// convex at the scale of its triangles' sagitta) are clipped to the few surface triangles that
// meet them in floating point (patch_clipping.hpp) or, where that refuses the cell, corefined
// with them (cell_clipping.hpp). Only a cell that neither can decide (faces coplanar with the
// surface, as a lattice cell beside a notch has) is intersected with a closed piece of the solid
// by CGAL's corefine_and_compute_intersection: those cells' particles are partitioned into
// boxes (halving the longest side until it is at most 8 reaches), and for each box the closed
// surface is clipped to the box widened by the reach (PMP::clip by an Iso_cuboid_3 with
// clip_volume, so the piece stays closed); a cell lies within the reach of its particle, so it is
// intersected with its box's piece instead of the whole surface.
#include <Eigen/Core>

#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"
#include "pbdwood/model/fracture_mesh.hpp"
#include "pbdwood/model/model.hpp"
#include "pbdwood/solver/numerics.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// The fracture mesh of the particles at `positions` (3 x N, inside the solid) in the solid bounded
/// by `surface` (closed, outward, checked by check_closed_surface). `reach` [m] bounds every cell
/// by the cube of that half-width about its particle, as for voronoi_cells: at least the largest
/// distance from a point of the solid to its nearest particle. `cuts` = PlaneCuts::never sends
/// every cell the surface meets through corefinement (to check the plane cuts against it). The
/// corefinements run in parallel (OpenMP).
/// Throws std::runtime_error naming the particle if CGAL cannot intersect its cell with the solid
/// (the result would not be a manifold surface).
FractureMesh voronoi_fracture_mesh(const Eigen::Matrix3Xd& positions, const SurfaceMesh& surface,
                                   double reach, PlaneCuts cuts = PlaneCuts::where_convex);

/// The fracture mesh of a scene's model at rest: its particles in the solid `surface` that
/// build_scene_model returned, with the reach of its builder (lattice: two cell diagonals, which
/// bounds the distance to the nearest site for any jitter below half a spacing; sampled:
/// FibreSamplingRule::reach spacings).
FractureMesh scene_fracture_mesh(const wood::Scene& scene, const Numerics& numerics,
                                 const Model& model, const SurfaceMesh& surface);

/// CGAL's view of cell i: whether its triangles form a closed surface (CGAL::is_closed of the
/// Surface_mesh they make) and the volume they enclose (PMP::volume, positive if they face
/// outward) [m^3].
struct CellCheck {
  bool closed = false;
  double volume = 0;
};
CellCheck check_cell(const FractureMesh& mesh, int cell);

/// What summary.json reports of a fracture mesh.
struct FractureMeshStatistics {
  int cells = 0;
  int clipped_cells = 0;       ///< cells the solid's surface cuts
  int closed_cells = 0;        ///< cells check_cell finds closed with positive volume
  double cell_volume_m3 = 0;   ///< sum of the cells' volumes
  double solid_volume_m3 = 0;  ///< enclosed by the surface (PMP::volume)
  double build_time_s = 0;
};
FractureMeshStatistics fracture_mesh_statistics(const FractureMesh& mesh,
                                                const SurfaceMesh& surface);

}  // namespace pbdwood
