#pragma once
// The degrees of freedom of the global (implicit) solver and the increments it takes on them.
//
// Layout of every DoF vector (Eigen::VectorXd of size()): particle i owns [6i, 6i + 3), its
// position [m], and [6i + 3, 6i + 6), its rotation vector [rad]; rod edge e owns
// [6N + 3e, 6N + 3e + 3), its rotation vector. Rotations are world-frame (left) increments,
// q <- exp(theta) q, the convention of every constraint kernel (model/quaternion.hpp).
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "pbdwood/model/model.hpp"

namespace pbdwood {

struct DofLayout {
  int particles = 0;
  int edges = 0;

  explicit DofLayout(const Model& m) : particles(m.particles.size()), edges(m.rods.edges.size()) {}
  int size() const { return 6 * particles + 3 * edges; }
  static int x(int i) { return 6 * i; }
  static int theta(int i) { return 6 * i + 3; }
  int edge(int e) const { return 6 * particles + 3 * e; }
};

/// Which degrees of freedom move: the complement of the clamped and driven particles, the fixed
/// (clamped) and cut rod frames, the normal component of every roller particle and of every
/// particle in contact with the ground, and the prescribed components of the particles of a
/// displacement load that leaves some free (Handle::partial). project() maps a DoF vector onto
/// the free subspace (an orthogonal projection), so that the solver's linear systems live on it.
struct FreeDofs {
  std::vector<unsigned char> position;  ///< N: 1 if the particle's position is free
  std::vector<unsigned char> rotation;  ///< N: 1 if the particle's orientation is free
  std::vector<unsigned char> edge;      ///< E: 1 if the edge frame is free
  /// Particles that may move only tangentially to a plane, with its unit normal: one entry per
  /// free roller particle, one per prescribed axis of each free particle of a partial
  /// displacement load (handle by handle, in the model's order), then the ground contacts.
  std::vector<int> sliding;
  std::vector<Eigen::Vector3d> sliding_normal;
  /// Per handle: its entries [first, second) of `sliding` (empty but for rollers and partial
  /// displacement loads).
  std::vector<std::pair<int, int>> handle_sliding;

  /// From the model's inverse masses and fixed frames, plus the roller supports' and partial
  /// displacement loads' particles.
  explicit FreeDofs(const Model& m);
  void project(Eigen::VectorXd& v) const;
  /// Per particle, the 3x3 projection that project() applies to its position: 0 if fixed, the
  /// product of (1 - n n^T) over its sliding normals (orthogonal ones, as supports have, give the
  /// projection onto their common tangent space), else 1.
  std::vector<Eigen::Matrix3d> position_projections() const;
};

/// Moves the model by the increment d (layout above): x += d_x, q <- exp(d_theta) q with the
/// exact exponential map, for particles and edges alike. Fixed DoFs must be zero in d.
void apply_increment(Model& m, const Eigen::VectorXd& d);

/// exp(theta) as a unit quaternion (exact; theta in radians, world frame).
Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& theta);

}  // namespace pbdwood
