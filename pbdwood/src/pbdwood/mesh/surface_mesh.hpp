#pragma once
// The closed triangle surface that mesh filling samples: read from STL, OBJ, OFF, PLY or a gmsh
// .msh, checked before use, and asked whether a point lies inside.
//
// Reading and checking are separate so that a generator's surface goes through the same checks as
// a file's. The geometry (self-intersection, orientation, inside tests, volume) is CGAL's Polygon
// Mesh Processing; the combinatorial checks (closed, manifold, consistently oriented) are counted
// here from the triangle list so that a rejection can say how many edges fail and show one.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "wood/scene.hpp"

namespace pbdwood {

/// A triangle surface. Vertices in metres; each triangle lists three vertex indices,
/// counter-clockwise seen from outside on a valid (outward-oriented) surface.
struct SurfaceMesh {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi triangles;
  /// Named physical surfaces of a gmsh file: name -> indices into `triangles`, ascending.
  std::map<std::string, std::vector<int>> face_groups;
};

/// Reads a triangle surface and multiplies its coordinates by `scale`. The format is chosen by the
/// extension: .stl (ASCII or binary), .obj, .off, .ply (CGAL's readers) or .msh (its triangles,
/// read with the gmsh API). Vertices at identical coordinates are merged (STL repeats them per
/// triangle). Throws wood::SceneError "<field>: <problem>" for an unreadable file, an unknown
/// extension, a face that is not a triangle, or a file without triangles.
SurfaceMesh read_surface_mesh(const std::filesystem::path& file, double scale,
                              const std::string& field);

/// Writes the surface as an ASCII STL with every coordinate to 17 significant digits, so that
/// reading it back (read_surface_mesh) gives the same points to the last bit. Throws
/// std::runtime_error naming the file if it cannot be written.
void write_surface_stl(const SurfaceMesh& mesh, const std::filesystem::path& file);

/// The box [lo, lo + size] as 12 outward triangles.
SurfaceMesh box_surface(const Eigen::Vector3d& size,
                        const Eigen::Vector3d& lo = Eigen::Vector3d::Zero());

/// The box [0, size] without the boxes `cutouts` (each clipped to the box), as one closed outward
/// surface: CGAL's corefine_and_compute_difference, cutout by cutout.
SurfaceMesh box_without(const Eigen::Vector3d& size, const std::vector<wood::Box>& cutouts);

/// Makes the triangles of a generated surface face outward where its patches come oriented apart
/// (gmsh orients each CAD face by its own parametrisation): CGAL's orient_polygon_soup, then
/// orient_to_bound_a_volume. Triangles keep their order. A file's surface is not passed through
/// this: an inconsistent file is refused, not repaired.
void orient_outward(SurfaceMesh& mesh);

/// Rejects a surface that cannot bound a solid: a degenerate triangle (zero area), a boundary edge
/// (not closed), an edge of more than two triangles or a vertex whose triangles form more than
/// one fan (not manifold), two triangles that traverse their shared edge the same way
/// (inconsistently oriented), intersecting triangles, or inward normals (inverted). Throws
/// wood::SceneError "<where>: <problem>: <count> <edges|faces|vertices>, e.g. <one of them>".
void check_closed_surface(const SurfaceMesh& mesh, const std::string& where);

/// Inside tests and the enclosed volume of a surface that passed check_closed_surface. Built once
/// (an AABB tree over the triangles); `inside` is const and may be called from several threads.
class SolidRegion {
 public:
  explicit SolidRegion(const SurfaceMesh& mesh);
  ~SolidRegion();
  SolidRegion(SolidRegion&&) noexcept;
  SolidRegion& operator=(SolidRegion&&) noexcept;

  /// True strictly inside the surface (points on it are outside).
  bool inside(const Eigen::Vector3d& x) const;
  /// Distance from x to the nearest point of the surface [m].
  double distance_to_surface(const Eigen::Vector3d& x) const;
  /// The triangles (indices into the surface's `triangles`, ascending) that meet the box
  /// [lo, hi]: CGAL's exact box-triangle test, through the AABB tree.
  std::vector<int> triangles_meeting(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;
  const SurfaceMesh& surface() const;  ///< the surface it was built from
  double volume() const;               ///< enclosed volume [m^3]
  Eigen::Vector3d lower() const;       ///< bounding box [m]
  Eigen::Vector3d upper() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace pbdwood
