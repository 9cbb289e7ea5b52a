#pragma once
// The cut that fracture makes through a group (Hädrich et al., "Interactive Wood Fracture",
// sec. 5): the plane passes through the group's particle with the crack normal, and the links
// across it go from every group that holds them, with the rod segments that cross it; and the
// fragments the remaining connectivity leaves. Through the solver's topology API
// (Solver::remove_group_member, Solver::cut_rod_edge, model/topology.hpp), so that its
// structures follow; a cut's work is bounded by the size of two rings of groups, independent of
// the model's size.
#include <Eigen/Core>
#include <vector>

#include "pbdwood/model/model.hpp"

namespace pbdwood {

class Solver;

/// Lookups the cuts need, built once from the model (O(N)): the group built around each particle
/// and the rod segments (stretch-shear constraints) at each particle.
struct FractureIndex {
  std::vector<int> group_of;         ///< per particle, -1 if no group is built around it
  std::vector<int> segment_offsets;  ///< N + 1, into segments
  std::vector<int> segments;         ///< stretch-shear indices, by particle
  explicit FractureIndex(const Model& m);
};

/// The links of group g across the plane n . (X - point) = 0 (rest positions; a particle on the
/// plane counts on the side n points to), wherever the model holds them: the groups whose
/// particle is a member of a group built around one of g's current members and that hold members
/// of g on both sides, each with those of g's members that lie on the other side from its own
/// particle; and the rod segments between two of g's members on opposite sides.
struct LinksAcross {
  std::vector<int> groups;
  std::vector<std::vector<int>> far_members;  ///< per entry of `groups`
  std::vector<int> segments;                  ///< stretch-shear indices
};
LinksAcross links_across(const Model& m, const FractureIndex& index, int g,
                         const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

/// What one cut removed.
struct CutCount {
  int members = 0, edges = 0;
};

/// Removes the links across the plane within group g (links_across): each group loses its far
/// members (a group keeps its last member) and the segments are cut.
CutCount cut_group(Solver& solver, const FractureIndex& index, int g, const Eigen::Vector3d& point,
                   const Eigen::Vector3d& normal);

/// Connected components of the particles through the groups' current memberships and the uncut
/// rod segments: 1 for an intact body, one more for every piece a crack frees. O(N).
int count_fragments(const Model& m);

}  // namespace pbdwood
