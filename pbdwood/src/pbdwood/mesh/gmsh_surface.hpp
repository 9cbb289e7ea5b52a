#pragma once
// The triangles of a gmsh .msh file (element type 2, 3-node triangle), read with the gmsh API.
#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace pbdwood {

struct GmshTriangles {
  Eigen::Matrix3Xd vertices;   ///< the nodes that triangles use, in file units
  Eigen::Matrix3Xi triangles;  ///< indices into vertices
};

/// Throws wood::SceneError "<where>: <problem>" if gmsh cannot read the file. Higher-order
/// triangles (types 9, 21, ...) are not read: their corner nodes would be taken as a coarser
/// surface without saying so, so a file with only those reports that it holds no triangles.
GmshTriangles read_gmsh_triangles(const std::filesystem::path& file, const std::string& where);

}  // namespace pbdwood
