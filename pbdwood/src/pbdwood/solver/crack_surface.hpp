#pragma once
// The open surface of a fracturing body on its Voronoi fracture mesh (model/fracture_mesh.hpp):
// the solid's own surface, and the faces between cells whose particles a cut has unlinked. The
// mesh never changes; a face between two cells is open once nothing links their particles.
#include <vector>

#include "pbdwood/model/fracture_mesh.hpp"
#include "pbdwood/model/model.hpp"

namespace pbdwood {

/// What a triangle of the fracture mesh is now.
enum FaceState : char { face_inside = 0, face_surface = 1, face_crack = 2 };

class CrackSurface {
 public:
  /// Records which faces between cells the model links at rest: particles i and j are linked
  /// while one is a member of the other's shape-matching group (what moves their cells together,
  /// skinning.hpp) or an uncut rod segment joins them.
  CrackSurface(const FractureMesh& mesh, const Model& model);

  /// Per triangle of the mesh: face_surface on the solid's surface, face_crack between cells
  /// linked at rest and no longer, face_inside otherwise. O(triangles x group size).
  std::vector<FaceState> faces(const FractureMesh& mesh, const Model& model) const;

 private:
  std::vector<char> m_linked_at_rest;  ///< per triangle
};

}  // namespace pbdwood
