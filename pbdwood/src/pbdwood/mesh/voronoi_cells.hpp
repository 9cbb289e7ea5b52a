#pragma once
// The Voronoi cells of a sampling, clipped to the solid (voro++ for the cells): each particle's
// volume, and its Voronoi neighbours, which are its Delaunay one ring.
#include <Eigen/Core>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood {

/// One particle's voro++ cell, bounded by the reach cube (voro_cells).
struct VoroCell {
  double volume = 0;               ///< [m^3], of the whole (unclipped) cell
  std::vector<int> neighbours;     ///< per face: the particle across it; negative for a wall
  std::vector<double> face_areas;  ///< per face [m^2]
  std::vector<double> vertices;    ///< x y z, x y z, ... in world coordinates [m]
  /// Per face: its vertex count k, then k indices into `vertices` (voro++'s face_vertices),
  /// clockwise seen from outside the cell; faces in the order of `neighbours`.
  std::vector<int> face_vertices;
};

/// The neighbour id of a face of the reach cube (voro++'s container walls are -1 to -6).
inline constexpr int kReachFace = -7;

/// Every particle's Voronoi cell among `positions` (3 x N), bounded by the box [lo, hi] (widened
/// to hold every particle) and by the cube of half-width `reach` [m] about the particle. Cell i is
/// element i.
std::vector<VoroCell> voro_cells(const Eigen::Matrix3Xd& positions, Eigen::Vector3d lo,
                                 Eigen::Vector3d hi, double reach);

struct VoronoiCells {
  /// Volume of each particle's cell within the solid [m^3]. A cell with every vertex inside the
  /// solid is taken whole (voro++'s exact volume); of a cell the surface crosses, the fraction
  /// of it inside the solid is measured on a regular grid of kClipSamples^3 points over its
  /// bounding box: exact volume x (points in the cell and the solid) / (points in the cell).
  std::vector<double> volume;
  /// Symmetric neighbour lists (i in neighbours[j] iff j in neighbours[i]), ascending. Two
  /// particles are neighbours if their cells share a face and the segment between them runs
  /// through the solid (tested at 1/4, 1/2, 3/4): cells that touch across a notch or the gap of
  /// a fork are not neighbours. A particle keeps at most `max_neighbours`: beyond that, the
  /// links through the smallest faces are dropped from both ends.
  std::vector<std::vector<int>> neighbours;
  int clipped = 0;  ///< cells the surface crosses
  static constexpr int kClipSamples = 8;
};

/// `reach` [m] bounds every cell by the cube of that half-width about its particle; it must be at
/// least the largest distance from a point of the solid to its nearest particle (for fill and
/// grow, FibreSamplingRule::reach), so that no material is cut off. Cells that reach out of a
/// thin solid then stay small, and their clipped volume is sampled finely.
VoronoiCells voronoi_cells(const Eigen::Matrix3Xd& positions, const SolidRegion& solid,
                           int max_neighbours, double reach);

}  // namespace pbdwood
