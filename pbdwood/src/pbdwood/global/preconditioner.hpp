#pragma once
// Preconditioners for CG on the global solver's Newton systems (global/global_solver.hpp).
//
//  - block Jacobi: the exact 6x6 (particle) and 3x3 (edge) diagonal blocks of the Hessian;
//  - rod lines: every rod's exact banded Hessian (its stretch-shear, bend-twist and coupling
//    terms) with the diagonal blocks of everything else, factored by CHOLMOD: a line smoother
//    along the stiff fibre direction, where point smoothers fail on anisotropic problems;
//  - two-level: either of the two plus an exact solve on a coarse space in which each spatial block
//  of
//    block_cells^3 lattice cells moves as one rigid body (6 DoF: x_i = t + w x (x_i - c_b),
//    theta_i = w), added (M^-1 = D^-1 + P (P^T H P)^-1 P^T). The Galerkin matrix P^T H P is built
//    from Hessian products by probing (blocks of one colour never couple to one block) and
//    factored by CHOLMOD. The low-frequency modes, bending and the shear transfer between rods
//    that local sweeps converge slowly, live in the coarse space (Xian, Tong and Liu 2019,
//    "A scalable Galerkin multigrid method for real-time simulation of deformable objects";
//    Mercier-Aubin and Kry 2024, "A multi-layer solver for XPBD").
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <memory>
#include <vector>

#include "pbdwood/global/dofs.hpp"
#include "pbdwood/global/elastic_terms.hpp"

namespace pbdwood {

/// out = H v on the free subspace (both sides projected).
using HessianOperator = std::function<void(const Eigen::VectorXd& v, Eigen::VectorXd& out)>;

class Preconditioner {
 public:
  enum class Kind { block_jacobi, two_level, rod_lines };

  /// affine: each block also deforms homogeneously (12 coarse DoF per block: translation,
  /// rotation and the 6 strain modes; Xian, Tong and Liu 2019), else it moves rigidly (6).
  Preconditioner(Kind kind, int block_cells, bool affine = false);
  ~Preconditioner();
  Preconditioner(Preconditioner&&) noexcept;
  Preconditioner& operator=(Preconditioner&&) noexcept;

  /// Builds the diagonal blocks (elastic blocks plus `inertia_scale` times the mass and inertia,
  /// 1/h^2 for a dynamic step, 0 for statics) and, for two_level, the coarse factor.
  void setup(const Model& m, const GroupLinearisation& lin, double inertia_scale,
             const FreeDofs& free, const HessianOperator& H);
  /// z = M^-1 r, projected onto the free subspace.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z, const FreeDofs& free) const;

  Kind kind() const { return m_kind; }
  int coarse_size() const { return m_coarse_size; }
  /// Hessian products spent on the last set-up (probing).
  int setup_products() const { return m_setup_products; }
  /// Bytes held: diagonal block inverses, prolongation and the coarse factor (CHOLMOD's count).
  std::size_t memory_bytes() const;

 private:
  void setup_coarse(const Model& m, const FreeDofs& free, const HessianOperator& H);
  void jacobi(const Eigen::VectorXd& r, Eigen::VectorXd& z, const FreeDofs& free) const;

  Kind m_kind;
  int m_block_cells;
  int m_modes;  ///< coarse DoFs per block, 6 or 12
  std::vector<Matrix6d> m_particle_inv;
  std::vector<Eigen::Matrix3d> m_edge_inv;
  Eigen::SparseMatrix<double> m_P;  ///< DoFs x 6 blocks, rows of fixed DoFs projected out
  int m_coarse_size = 0;
  int m_setup_products = 0;
  struct Factor;
  std::unique_ptr<Factor> m_factor;
  mutable Eigen::VectorXd m_work;  ///< apply() scratch
};

}  // namespace pbdwood
