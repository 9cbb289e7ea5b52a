#pragma once
// The failure state of every shape-matching group, the test each group makes before it may break
// (Hädrich et al., "Interactive Wood Fracture", sec. 5): the group's stress in the fibre frame,
// sigma = D eps from its co-rotated strain (group_strain.hpp) and the material's moduli per axis
// D = diag(E_L, E_R, E_T, G_RT, G_LT, G_LR), the stiffness the model has (it has no Poisson
// coupling), and the Hashin-type indices of wood::failure_indices, the criterion that
// fem_reference's damage initiates with, so that a strength means the same in both methods.
#include <Eigen/Core>
#include <vector>

#include "pbdwood/model/model.hpp"

namespace pbdwood {

/// The modes of wood::FailureIndices, in the row order of GroupFailure::index.
enum FailureMode : int {
  fibre_tension = 0,
  fibre_compression = 1,
  matrix_tension = 2,
  matrix_compression = 3
};
inline constexpr int kFailureModes = 4;
inline constexpr const char* kFailureModeNames[kFailureModes] = {
    "fibre_tension", "fibre_compression", "matrix_tension", "matrix_compression"};

/// One column per group.
struct GroupFailure {
  /// Co-rotated strain in the fibre frame (group_strain), Voigt [L, R, T, RT, LT, LR],
  /// engineering shear [-].
  Eigen::Matrix<double, 6, Eigen::Dynamic> strain;
  /// Fibre-frame stress D strain, same order [Pa].
  Eigen::Matrix<double, 6, Eigen::Dynamic> stress;
  /// Index of each mode (FailureMode rows); >= 1: the mode has failed.
  Eigen::Matrix<double, kFailureModes, Eigen::Dynamic> index;
  /// The mode with the largest index, failed or not.
  std::vector<signed char> critical_mode;
};

/// The stiffness the model has in its fibre frame: each axis's modulus of the material without
/// the Poisson coupling, which shape matching and the rods do not have (docs/solver.md,
/// "Stiffness mapping"), D = diag(1 / S_ii) = diag(E_L, E_R, E_T, G_RT, G_LT, G_LR), S the
/// compliance. The full stiffness C = S^-1 would read the model's uncontracted section under a
/// pull along L as a transverse stress C_RL eps_L, up to 1.2 f_t90 at f_t0 in spruce, and fail
/// the matrix before the fibres.
wood::Matrix6d axis_moduli(const wood::OrthotropicElasticity& elastic);

/// Evaluates every group of `model` into `out` (resized to the group count). O(members).
void evaluate_group_failure(const Model& model, GroupFailure& out);

}  // namespace pbdwood
