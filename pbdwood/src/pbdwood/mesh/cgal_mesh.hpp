#pragma once
// The CGAL surface mesh the mesh library's geometry runs on (Polygon Mesh Processing), and the
// conversion of a triangle list to it.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Core>

#include "pbdwood/mesh/surface_mesh.hpp"

namespace pbdwood {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = CgalKernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<CgalPoint>;

/// The triangles (3 x F, indices into the 3 x V vertices) of a closed, consistently oriented
/// surface as a CGAL mesh: vertex i and face t keep their indices.
CgalMesh to_cgal(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles);
inline CgalMesh to_cgal(const SurfaceMesh& s) { return to_cgal(s.vertices, s.triangles); }

/// A CGAL mesh's vertices and triangles, after collect_garbage: vertex and face indices kept.
SurfaceMesh from_cgal(CgalMesh m);

}  // namespace pbdwood
