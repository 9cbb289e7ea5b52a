#pragma once
// The Voronoi cells of a sampling, clipped to the solid (voro++ for the cells): each particle's
// volume, and its Voronoi neighbours, which are its Delaunay one ring.
#include <Eigen/Core>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood {

/// Where a particle's cell stands against the solid's surface.
enum class CellFit : unsigned char {
  inside,   ///< no surface triangle meets the cell: it is whole, inside the solid
  cut,      ///< cut to the solid by the planes of the convex patch of surface it meets: exact
  crossed,  ///< the surface crosses it and is not convex there: left uncut
};

/// One particle's voro++ cell, bounded by the reach cube (voro_cells).
struct VoroCell {
  CellFit fit = CellFit::inside;
  double volume = 0;               ///< [m^3], of the cell as given (cut for CellFit::cut)
  std::vector<int> neighbours;     ///< per face: the particle across it; negative for a wall
  std::vector<double> face_areas;  ///< per face [m^2]
  std::vector<double> vertices;    ///< x y z, x y z, ... in world coordinates [m]
  /// Per face: its vertex count k, then k indices into `vertices` (voro++'s face_vertices),
  /// clockwise seen from outside the cell; faces in the order of `neighbours`.
  std::vector<int> face_vertices;
  /// The particles across the faces of the uncut cell, and those faces' areas [m^2]: the
  /// Delaunay one ring, whatever the cut.
  std::vector<int> ring;
  std::vector<double> ring_areas;
};

/// The neighbour id of a face of the reach cube (voro++'s container walls are -1 to -6), and of a
/// face on the solid's surface, cut by its plane.
inline constexpr int kReachFace = -7;
inline constexpr int kSurfacePlaneFace = -8;

/// Whether voro_cells cuts the cells the surface meets where its planes suffice (convex_patch.hpp),
/// or leaves every cell the surface meets crossed (to compare the cut against corefinement).
enum class PlaneCuts : unsigned char { where_convex, never };

/// Every particle's Voronoi cell among `positions` (3 x N, inside the solid), bounded by the
/// solid's bounding box (widened to hold every particle) and by the cube of half-width `reach`
/// [m] about the particle, then classified against the surface and, where it is convex, cut to
/// the solid. Cell i is element i.
std::vector<VoroCell> voro_cells(const Eigen::Matrix3Xd& positions, const SolidRegion& solid,
                                 double reach, PlaneCuts cuts = PlaneCuts::where_convex);

/// How voronoi_cells measures the volume of a cell the surface crosses where it is not convex:
/// the cell clipped to the surface patch (patch_clipping.hpp, exact), or sampled on a grid. The
/// grid is the fallback where the clipping refuses a cell; `sampled` forces it, to measure it.
enum class CrossedVolume : unsigned char { clipped, sampled };

struct VoronoiCells {
  /// Volume of each particle's cell within the solid [m^3]: voro++'s exact volume of the cell, of
  /// the cell cut by the planes of a convex patch of surface (CellFit), or of the cell clipped to
  /// the surface where it is not convex (CrossedVolume::clipped). Where that clipping refuses a
  /// cell, the fraction inside the solid is measured on a regular grid of kClipSamples^3 points
  /// over its bounding box: volume x (points in the cell and the solid) / (points in the cell).
  std::vector<double> volume;
  /// Symmetric neighbour lists (i in neighbours[j] iff j in neighbours[i]), ascending. Two
  /// particles are neighbours if their uncut cells share a face and the segment between them runs
  /// through the solid (tested at 1/4, 1/2, 3/4): cells that touch across a notch or the gap of
  /// a fork are not neighbours. A particle keeps at most `max_neighbours`: beyond that, the
  /// links through the smallest faces are dropped from both ends.
  std::vector<std::vector<int>> neighbours;
  int clipped = 0;  ///< cells the surface meets (cut or crossed)
  int crossed = 0;  ///< of those, the cells the surface crosses where it is not convex
  int sampled = 0;  ///< of those, the cells whose volume is sampled on the grid
  static constexpr int kClipSamples = 8;
};

/// `reach` [m] bounds every cell by the cube of that half-width about its particle; it must be at
/// least the largest distance from a point of the solid to its nearest particle (for fill and
/// grow, FibreSamplingRule::reach), so that no material is cut off. Cells that reach out of a
/// thin solid then stay small, and their clipped volume is sampled finely.
VoronoiCells voronoi_cells(const Eigen::Matrix3Xd& positions, const SolidRegion& solid,
                           int max_neighbours, double reach,
                           PlaneCuts cuts = PlaneCuts::where_convex,
                           CrossedVolume crossed = CrossedVolume::clipped);

}  // namespace pbdwood
