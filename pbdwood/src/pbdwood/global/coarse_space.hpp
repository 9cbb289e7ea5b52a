#pragma once
// The coarse level of the global solver's two-level preconditioner (global/preconditioner.hpp).
//
// Each spatial block of b^3 lattice cells (in fibre coordinates) moves as one rigid body, 6 DoF:
// x_i = t + w x (x_i - c_b), theta_i = w; with affine blocks it also deforms homogeneously,
// x_i += S (x_i - c_b) with S symmetric, 12 DoF (Xian, Tong and Liu 2019, "A scalable Galerkin
// multigrid method for real-time simulation of deformable objects"). P maps coarse DoFs to fine
// ones; it is applied matrix-free from each particle's block and offset x_i - c_b at set-up, then
// projected onto the free subspace (32 bytes per particle against 180 for P stored). The Galerkin
// matrix P^T H P is built from Hessian
// products by probing: blocks of one colour class are further apart than any term reaches, so
// one product H P e per class and mode gives all their columns. It is factored by CHOLMOD.
//
// The block size: the smallest b >= the requested one whose coarse factor, as CHOLMOD's symbolic
// analysis predicts it, holds no more nonzeros than the fine level's smoother. A 3D factor's fill
// grows faster than its size (nested dissection: nnz(L) ~ N^(4/3)), so a fixed b would let the
// coarse level outgrow the fine one as the model is refined; bounding it by the smoother keeps
// the preconditioner's memory and time per application linear in the model, at the price of a
// few more CG iterations when b grows (docs/performance.md).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <memory>
#include <vector>

#include "pbdwood/global/dofs.hpp"
#include "pbdwood/model/model.hpp"

namespace pbdwood {

/// out = H v on the free subspace (both sides projected).
using HessianOperator = std::function<void(const Eigen::VectorXd& v, Eigen::VectorXd& out)>;

class CoarseSpace {
 public:
  /// affine: 12 coarse DoF per block, else 6 (rigid).
  CoarseSpace(int min_block_cells, bool affine);
  ~CoarseSpace();
  CoarseSpace(CoarseSpace&&) noexcept;
  CoarseSpace& operator=(CoarseSpace&&) noexcept;

  /// Builds P at the current positions and factors P^T H P. budget_nonzeros: the most nonzeros
  /// the coarse factor may hold (the fine smoother's), which sets the block size.
  void setup(const Model& m, const FreeDofs& free, const HessianOperator& H,
             double budget_nonzeros);
  /// z += P (P^T H P)^-1 P^T r for r on the free subspace (CG's residuals are); z is left for the
  /// caller to project.
  void add_correction(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  int size() const { return m_size; }
  int block_cells() const { return m_block_cells; }
  int setup_products() const { return m_setup_products; }
  /// Bytes held: the prolongation's data and the factor (CHOLMOD's count).
  std::size_t memory_bytes() const;

 private:
  int m_min_block_cells;
  int m_modes;
  int m_block_cells = 0;
  int m_size = 0;
  int m_setup_products = 0;
  /// Takes the blocks of the particles and edges, and the offsets from the blocks' mass centres.
  void set_offsets(const Model& m, std::vector<int> particle_block, std::vector<int> edge_block,
                   int blocks);
  /// v += P c before the projection: x_i += t_b + w_b x y_i (+ S_b y_i), theta_i += w_b and
  /// edge frames += w_b of their first particle's block.
  void prolong_add(const Eigen::VectorXd& c, Eigen::VectorXd& v) const;
  /// c = P^T r, r on the free subspace.
  void restrict_to(const Eigen::VectorXd& r, Eigen::VectorXd& c) const;

  std::vector<int> m_particle_block, m_edge_block;  ///< edge -1: no segment, not in P
  Eigen::Matrix3Xd m_offset;                        ///< y_i = x_i - c_b at set-up [m]
  struct Factor;
  std::unique_ptr<Factor> m_factor;
};

}  // namespace pbdwood
