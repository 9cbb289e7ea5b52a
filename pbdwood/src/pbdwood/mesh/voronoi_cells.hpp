#pragma once
// The Voronoi cells of a sampling, clipped to the solid (voro++ for the cells): each particle's
// volume, and its Voronoi neighbours, which are its Delaunay one ring.
#include <Eigen/Core>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood {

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
