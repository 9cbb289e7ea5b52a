#pragma once
// Fill and grow (Hädrich et al., "Interactive Wood Fracture", sec. 3): the solid is filled with
// seed particles at a minimum distance (Poisson disk sampling, Bridson 2007), then rods grow from
// the seeds along the fibre field, one particle per spacing, until they leave the solid or run
// into another rod. A seed that a growing rod comes close to is deleted and the rod takes its
// place, so the rods sample the volume continuously and every particle ends up on a rod, but for
// a seed boxed in by rods on both sides along its fibre, left as a single particle.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pbdwood/mesh/surface_mesh.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// Distances of fill and grow, as fractions of the spacing.
struct FibreSamplingRule {
  /// Seeds are at least one spacing apart (Poisson disk radius).
  static constexpr double seed_distance = 1.0;
  /// A new rod particle deletes the seeds within this distance, and stops at another rod's
  /// particle within it: the least distance between particles of different rods.
  static constexpr double clearance = 0.8;
  /// Every particle lies at least this far inside the surface along each axis (tested at the six
  /// points x +- margin e_a), so that no Voronoi cell is a sliver cut off by the surface.
  static constexpr double margin = 0.1;
  /// A bound on the distance from any point of the solid to its nearest particle. A point at
  /// least the margin inside had a seed within the seed distance (Poisson disk sampling leaves no
  /// larger hole, Bridson's 30 candidates nearly so); if a rod deleted that seed, a rod particle
  /// lies within the clearance of it: 1.8 (1.85 with 5 % for Bridson). Nearer the surface add
  /// sqrt(3) margins: 2.02.
  static constexpr double reach = 2.1;
};

struct FibreSampling {
  Eigen::Matrix3Xd positions;  ///< [m], every one inside the solid
  /// Chains of particle indices along the fibres, consecutive particles one spacing apart; every
  /// particle is in exactly one chain (a chain of one is a particle on no rod).
  std::vector<std::vector<int>> rods;
};

/// Deterministic for a given seed (the random numbers are SplitMix64's, not the standard
/// library's, so they do not depend on the implementation). The fibre direction at x is the first
/// column of fibres.frame_at(x); a rod stops where the field is undefined (an arc field's axis).
FibreSampling sample_fibres(const SolidRegion& solid, const wood::FiberField& fibres,
                            double spacing, std::uint64_t random_seed);

}  // namespace pbdwood
