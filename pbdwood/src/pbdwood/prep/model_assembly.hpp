#pragma once
// Finishing a model whose particles are placed: its shape-matching groups, rods and couplings,
// their stiffness (prep/stiffness_mapping.hpp) and the colourings of every constraint array.
// Two kinds of sampling feed it: the lattice (prep/lattice_builder.hpp) and irregular samplings
// of a solid (mesh/), which bring their own groups, per-particle fibre frames and volumes.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "pbdwood/model/model.hpp"

namespace pbdwood {

/// Which constraint families finish_model creates.
struct ModelParts {
  bool groups = true;    ///< shape matching (one group per particle)
  bool coupling = true;  ///< particle-rod orientation coupling
};

/// The topology of an irregular sampling, per particle.
struct SampledTopology {
  /// The members of each particle's group, the particle itself first (its Voronoi one ring).
  std::vector<std::vector<int>> members;
  /// The rest fibre frame at each particle, world from fibre (columns L, R, T).
  std::vector<Eigen::Quaterniond> fibre_frame;
};

/// Finishes a lattice model whose particles (with mass, inverse mass, orientation), material and
/// cell_size are set: creates the groups from `lattice_index` (3xN integer lattice coordinates;
/// each particle with its face and edge neighbours), rod segments and their constraints along
/// `rod_chains`, the stiffness split, and the colourings. Rods carry the tributary section
/// h_R x h_T of the lattice; each group's stiffness follows the isotropic rule of
/// stiffness_mapping.hpp, exact for interior lattice groups. Exposed for tests and tools that
/// build single rods or small bodies by hand.
void finish_model(Model& model, const Eigen::Matrix3Xi& lattice_index,
                  const std::vector<std::vector<int>>& rod_chains, ModelParts parts = {});

/// Finishes a model from an irregular sampling whose particles' masses are rho times their
/// volumes. Each group's stiffness follows the per-axis rule of stiffness_mapping.hpp with its
/// own second moments; each rod segment carries the volume its two particles give it (a particle
/// shares its volume among its segments in proportion to their lengths), as a square section.
void finish_model(Model& model, const SampledTopology& topology,
                  const std::vector<std::vector<int>>& rod_chains, ModelParts parts = {});

}  // namespace pbdwood
