#pragma once
// The Voronoi fracture mesh: each particle's Voronoi cell clipped to the solid, a closed triangle
// surface tied to its particle (built by mesh/voronoi_fracture_mesh.hpp, moved by
// solver/skinning.hpp). Cells do not share vertices, so that a face between two cells can open
// when the link between their particles is cut.
#include <Eigen/Core>
#include <vector>

namespace pbdwood {

/// The particle on the other side of a triangle that lies on the solid's surface.
inline constexpr int kSurfaceFace = -1;

struct FractureMesh {
  /// 3 x V rest positions of the vertices [m]. Cell i owns the columns
  /// [vertex_offsets[i], vertex_offsets[i + 1]).
  Eigen::Matrix3Xd rest_vertices;
  /// 3 x F vertex indices (columns of rest_vertices) of each triangle, counter-clockwise seen from
  /// outside its cell. Cell i owns the columns [triangle_offsets[i], triangle_offsets[i + 1]),
  /// and its triangles index only its own vertices.
  Eigen::Matrix3Xi triangles;
  std::vector<int> triangle_cell;  ///< F: the particle whose cell holds the triangle
  /// F: the particle whose cell lies across the triangle (the two share that Voronoi face), or
  /// kSurfaceFace where the triangle lies on the solid's surface. The mesh itself never changes:
  /// whether a face between two cells is open follows from whether their particles are linked.
  std::vector<int> triangle_neighbour;
  std::vector<int> vertex_offsets;    ///< N + 1
  std::vector<int> triangle_offsets;  ///< N + 1
  std::vector<double> volume;         ///< N: each cell's volume [m^3]
  std::vector<char> clipped;          ///< N: 1 where the solid's surface cuts the cell

  int cells() const { return static_cast<int>(volume.size()); }
  int vertex_count() const { return static_cast<int>(rest_vertices.cols()); }
  int triangle_count() const { return static_cast<int>(triangles.cols()); }
};

}  // namespace pbdwood
