#pragma once
// The solid of a skeleton, built with gmsh's OpenCASCADE kernel, for both methods: pbdwood meshes
// its surface with triangles (pbdwood/mesh/gmsh_surface.hpp), fem_reference its volume with
// tetrahedra (write_skeleton_volume_mesh). Links gmsh only (no HDF5), so either process can use it.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "wood/skeleton.hpp"

namespace wood {

/// gmsh keeps one global model: a session initialises gmsh (terminal output off) and finalises
/// it on every exit path, leaving OpenMP's thread count as it found it. One session at a time per
/// process.
class GmshSession {
 public:
  GmshSession();
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

 private:
  int m_omp_threads;
};

/// The number of separate solids the cones make: two touch where their axes come within the sum
/// of their largest radii.
int skeleton_solid_count(const std::vector<SkeletonSegment>& segments);

/// Adds to gmsh's current model (inside a GmshSession) the union of the segments' truncated cones,
/// with a ball at every point where two or more segment ends meet (radius: the largest of theirs
/// there), fused into one solid (OpenCASCADE booleans), and synchronises the model. The ends no
/// other segment meets stay flat. Throws SceneError "<where>: ..." if the segments do not make one
/// solid or the booleans fail.
void add_skeleton_solid(const std::vector<SkeletonSegment>& segments, const std::string& where);

/// Names the physical groups of the solid add_skeleton_solid left in gmsh's current model:
///   "wood"                      the volume (3, tag 1),
///   "seg<i>_from", "seg<i>_to"  each flat free end of segment i (0-based), a surface (2),
///   "bark"                      the rest of the boundary (2).
/// A free end is the plane face whose centroid is the end point. Returns the free ends' names in
/// segment order. Throws SceneError "<where>[i]: ..." (`where` names the segments' key) for a free
/// end that is not a whole flat face of the solid (another segment cuts it).
std::vector<std::string> add_skeleton_physical_groups(const std::vector<SkeletonSegment>& segments,
                                                      const std::string& where);

/// What write_skeleton_volume_mesh wrote.
struct SkeletonVolumeMesh {
  std::size_t nodes = 0;                ///< of the linear tetrahedra
  std::size_t tetrahedra = 0;           ///< gmsh element type 4
  std::vector<std::string> end_groups;  ///< the free ends' physical surfaces, seg<i>_from / _to
};

/// Meshes the skeleton's solid (add_skeleton_solid) with linear tetrahedra of target edge
/// `edge` [m] (gmsh's Delaunay, sizes between edge / 2 and edge) and writes them to `msh` (MSH
/// 4.1, ASCII) with the physical groups of add_skeleton_physical_groups. Only the elements of
/// physical groups are saved (the tetrahedra and their boundary triangles). Deterministic: the same
/// segments and edge give the same file. Opens its own GmshSession. Throws SceneError "<where>:
/// ..." for the solid's errors (add_skeleton_solid), a free end that is not a flat face of the
/// solid, and a failure of the mesher; std::runtime_error if the file cannot be written.
SkeletonVolumeMesh write_skeleton_volume_mesh(const std::vector<SkeletonSegment>& segments,
                                              double edge, const std::filesystem::path& msh,
                                              const std::string& where);

}  // namespace wood
