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

SurfaceMesh from_cgal(CgalMesh m) {
  m.collect_garbage();
  SurfaceMesh out;
  out.vertices.resize(3, static_cast<Eigen::Index>(m.number_of_vertices()));
  for (CgalMesh::Vertex_index v : m.vertices()) {
    const CgalPoint& p = m.point(v);
    out.vertices.col(static_cast<Eigen::Index>(v.idx())) = Eigen::Vector3d(p.x(), p.y(), p.z());
  }
  out.triangles.resize(3, static_cast<Eigen::Index>(m.number_of_faces()));
  Eigen::Index t = 0;
  for (CgalMesh::Face_index f : m.faces()) {
    int k = 0;
    for (CgalMesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
      out.triangles(k++, t) = static_cast<int>(v.idx());
    ++t;
  }
  return out;
}

}  // namespace pbdwood
