#pragma once
// Moves the Voronoi fracture mesh (model/fracture_mesh.hpp) with the particles by linear blend
// skinning (Magnenat-Thalmann et al. 1988, "Joint-dependent local deformations for hand
// animation and object grasping"; Kavan et al. 2007, "Skinning with dual quaternions", eq. 1).
#include <Eigen/Core>

#include "pbdwood/model/fracture_mesh.hpp"
#include "pbdwood/model/model.hpp"

namespace pbdwood {

/// The current position of every vertex of `mesh` (3 x V, written to `x`). A vertex v of cell i,
/// at rest X_v, follows particle i and its current neighbours j (the current members of the
/// shape-matching group centred on i, model/shape_matching_groups.hpp), each carrying it rigidly:
///     x_v = sum_j w_j (x_j + R_j R0_j^T (X_v - X_j)),   sum_j w_j = 1,
/// with x_j, R_j the particle's current position and orientation and X_j, R0_j its rest ones
/// (R0_j = I: a particle's orientation is its rotation from rest, model/particles.hpp). The
/// weights are inverse squared rest distances, w_j ~ 1 / |X_v - X_j|^2 (Shepard's interpolation,
/// Shepard 1968): each term is particle j's rigid prediction of the vertex, whose error grows with
/// the distance it extrapolates over, so the nearest particles (the ones whose cells meet at the
/// vertex) dominate. A vertex at a particle takes that particle's motion alone.
///
/// The weights come from the group's members as they are now: a member removed by fracture
/// (model/topology.hpp) no longer moves the cell. Any normalised weights reproduce the rest mesh
/// at rest and move it rigidly under a rigid motion of the particles. O(V x group size).
void skin_fracture_mesh(const FractureMesh& mesh, const Model& model, Eigen::Matrix3Xd& x);

}  // namespace pbdwood
