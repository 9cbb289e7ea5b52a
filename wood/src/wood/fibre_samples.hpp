#pragma once
// A fibre field given by samples: the fibre frame (L, R) at scattered points, measured (a CT scan,
// a grain survey) or computed by another tool, interpolated in between.
#include <Eigen/Core>
#include <memory>

namespace wood {

/// Interpolates the frame by the modified Shepard method (Franke & Nielson, "Smooth
/// interpolation of large sets of scattered data", Int. J. Numer. Meth. Eng. 15, 1980; Renka,
/// ACM TOMS 14(2), 1988): at x, with d_i the distances to the k + 1 nearest samples (ascending),
///   w_i = ((d_{k+1} - d_i) / (d_{k+1} d_i))^2,  i = 1..k,
/// a weight that falls to zero at the (k+1)-th sample, so the field is continuous where the set of
/// nearest samples changes (plain inverse-distance weighting over the k nearest jumps there). It
/// is exact at every sample (w -> infinity as d -> 0) and reproduces a constant field exactly.
/// Fibre directions are axes (L and -L are the same grain), so each sample's L and R are taken
/// with the sign that agrees with the nearest sample's before they are averaged:
///   L = normalise(sum_i w_i s_i L_i), R = normalise(r - (r.L) L) with r = sum_i w_i t_i R_i,
///   T = L x R.
/// The error for a smooth field sampled at spacing h is first order, O(h |grad L|) (Shepard
/// weights have flat spots at the samples).
class FibreSamples {
 public:
  /// `x`, `L`, `R`: 3 x N, N >= 1; L and R unit and |L . R| small (the reader checks). R is made
  /// exactly normal to L here.
  FibreSamples(Eigen::Matrix3Xd x, Eigen::Matrix3Xd L, Eigen::Matrix3Xd R);
  ~FibreSamples();
  FibreSamples(const FibreSamples&) = delete;
  FibreSamples& operator=(const FibreSamples&) = delete;

  /// Columns L, R, T at x (an orthonormal, right-handed frame). Throws std::domain_error where the
  /// weighted directions cancel (samples of opposite grain at equal distance).
  Eigen::Matrix3d frame_at(const Eigen::Vector3d& x) const;

  Eigen::Index size() const { return m_x.cols(); }
  const Eigen::Matrix3Xd& positions() const { return m_x; }

  /// Samples blended at each point (the k above).
  static constexpr int kNeighbours = 8;

 private:
  struct Tree;
  Eigen::Matrix3Xd m_x, m_L, m_R;
  std::unique_ptr<Tree> m_tree;  ///< nanoflann k-d tree over m_x
};

}  // namespace wood
