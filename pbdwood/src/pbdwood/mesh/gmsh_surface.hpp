#pragma once
// Triangle surfaces through the gmsh API: the triangles of a .msh file (element type 2, 3-node
// triangle), and the surface of a skeleton's solid built with gmsh's OpenCASCADE kernel.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "wood/skeleton.hpp"

namespace pbdwood {

struct GmshTriangles {
  Eigen::Matrix3Xd vertices;   ///< the nodes that triangles use, in file units
  Eigen::Matrix3Xi triangles;  ///< indices into vertices
  /// The named physical surfaces (dimension 2): name -> indices into `triangles`, ascending.
  std::map<std::string, std::vector<int>> groups;
};

/// Throws wood::SceneError "<where>: <problem>" if gmsh cannot read the file. Higher-order
/// triangles (types 9, 21, ...) are not read: their corner nodes would be taken as a coarser
/// surface without saying so, so a file with only those reports that it holds no triangles.
GmshTriangles read_gmsh_triangles(const std::filesystem::path& file, const std::string& where);

/// The surface of the skeleton's solid (wood::add_skeleton_solid: the union of the segments'
/// truncated cones and the joint balls, fused by OpenCASCADE), meshed with triangles of edge
/// between `mesh_size` / 2 and `mesh_size` [m]. The ends no other segment meets stay flat. The
/// triangles are oriented as gmsh leaves them (per CAD face); orient_outward (surface_mesh.hpp)
/// makes them face out. With `named_groups`, `groups` holds the physical surfaces of
/// wood::add_skeleton_physical_groups (seg<i>_from, seg<i>_to, bark), which also refuses a free
/// end that another segment cuts. Throws wood::SceneError "<where>: ..." if the booleans do not
/// give one solid.
GmshTriangles skeleton_triangles(const std::vector<wood::SkeletonSegment>& segments,
                                 double mesh_size, const std::string& where,
                                 bool named_groups = false);

}  // namespace pbdwood
