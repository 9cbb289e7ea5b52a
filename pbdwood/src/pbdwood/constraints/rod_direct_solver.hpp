#pragma once
// Direct solve of a whole rod per iteration (Deul, Kugelstadt, Weiler and Bender 2018, "Direct
// position-based solver for stiff rods", CGF 37(6)): all stretch-shear and bend-twist
// constraints of one rod are linearised and solved together,
//   (J W J^T + alpha~) dlambda = -C - alpha~ lambda,
// instead of one after another. Ordered along the rod, each constraint couples only to its two
// neighbours on either side, so the matrix is banded (half-bandwidth 8 with 3-vector
// constraints) and the solve costs O(n) in the rod's length. The stiff longitudinal response is
// then exact in every iteration, whatever the rod's length or stiffness, which Gauss-Seidel only
// reaches after O(n^2) sweeps.
#include <cstddef>
#include <vector>

#include "pbdwood/model/particles.hpp"
#include "pbdwood/model/rods.hpp"

namespace pbdwood {

/// One linearised solve of rod r; applies the corrections and accumulates the multipliers. The
/// reference for solve_rods_direct_batch, and the solver for rods that do not fit its layout.
/// With first_iteration the rod's stored multipliers are taken as zero (the substep's start) and
/// overwritten, so that the solver needs no zeroing pass over them.
void solve_rod_direct(RodSet& rods, int r, Particles& p, double dt, bool first_iteration = false);

/// Number of rods solve_rods_direct_batch solves at once (one per SIMD lane).
inline constexpr int kRodDirectBatch = 4;

/// Rods grouped for the batched direct solve, built once from the rod set (rebuild it when the
/// rods change). A batch lays its rods out on common positions 0 .. positions-1: bend-twist
/// constraints at even positions, stretch-shear at odd ones, which is the order
/// [clamp] SS_0 BT_0 SS_1 ... SS_n-1 [clamp] of RodSet::items once a rod that starts with SS_0
/// is shifted by one; positions a rod does not fill are padding (identity blocks, decoupled).
struct RodDirectBatches {
  struct Batch {
    int count = 0;      ///< rods in this batch, 1 .. kRodDirectBatch
    int positions = 0;  ///< common length of the layout
    int rod[kRodDirectBatch] = {};
    int shift[kRodDirectBatch] = {};   ///< position of the rod's first item (0 or 1)
    int length[kRodDirectBatch] = {};  ///< items of the rod
  };
  std::vector<Batch> batches;  ///< rods of similar length together, longest first
  /// Rods whose items do not alternate SS/BT along one chain with exactly the coupling pattern
  /// the batched solve assumes (checked body by body); solved one at a time by solve_rod_direct.
  std::vector<int> scalar_rods;

  int tasks() const { return static_cast<int>(batches.size() + scalar_rods.size()); }
  std::size_t bytes() const {
    return batches.capacity() * sizeof(Batch) + scalar_rods.capacity() * sizeof(int);
  }
};

/// Groups the rods of `rods` for solve_rods_direct_batch.
RodDirectBatches plan_rod_direct_batches(const RodSet& rods);

/// solve_rod_direct for the rods of one batch, one rod per SIMD lane: the same linearisation,
/// block assembly, block Cholesky factorisation, triangular solves and corrections, in the same
/// order per rod (results differ from the scalar solve by FMA contraction and rounding only).
/// Rods of a batch share no degree of freedom, and different batches none either.
void solve_rods_direct_batch(RodSet& rods, const RodDirectBatches::Batch& batch, Particles& p,
                             double dt, bool first_iteration = false);

}  // namespace pbdwood
