#include "pbdwood/mesh/cgal_mesh.hpp"

#include <vector>

namespace pbdwood {

CgalMesh to_cgal(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles) {
  CgalMesh m;
  std::vector<CgalMesh::Vertex_index> v(static_cast<std::size_t>(vertices.cols()));
  for (Eigen::Index i = 0; i < vertices.cols(); ++i)
    v[i] = m.add_vertex(CgalPoint(vertices(0, i), vertices(1, i), vertices(2, i)));
  for (Eigen::Index t = 0; t < triangles.cols(); ++t)
    m.add_face(v[triangles(0, t)], v[triangles(1, t)], v[triangles(2, t)]);
  return m;
}

}  // namespace pbdwood
