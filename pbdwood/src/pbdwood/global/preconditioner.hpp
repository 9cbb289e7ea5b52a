#pragma once
// Preconditioners for CG on the global solver's Newton systems (global/global_solver.hpp).
//
//  - block Jacobi: the exact 6x6 (particle) and 3x3 (edge) diagonal blocks of the Hessian;
//  - rod lines: every rod's exact banded Hessian (its stretch-shear and bend-twist terms) with
//    the diagonal blocks of everything else, factored as a simplicial LDL^T in rod order (no
//    fill): a line smoother along the stiff fibre direction, where point smoothers fail on
//    anisotropic problems;
//  - two-level: either of the two plus an exact solve on a coarse space of rigid (or affine)
//    blocks, added: M^-1 = S^-1 + P (P^T H P)^-1 P^T (global/coarse_space.hpp). The
//    low-frequency modes, bending and the shear transfer between rods that local sweeps converge
//    slowly, live in the coarse space (Xian, Tong and Liu 2019, "A scalable Galerkin multigrid
//    method for real-time simulation of deformable objects"; Mercier-Aubin and Kry 2024, "A
//    multi-layer solver for XPBD").
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

#include "pbdwood/global/coarse_space.hpp"
#include "pbdwood/global/dofs.hpp"
#include "pbdwood/global/elastic_terms.hpp"

namespace pbdwood {

class Preconditioner {
 public:
  enum class Kind { block_jacobi, two_level, rod_lines };

  /// block_cells: the smallest coarse block, in lattice cells a side (CoarseSpace chooses the
  /// size from it). affine: each block also deforms homogeneously (12 coarse DoF per block:
  /// translation, rotation and the 6 strain modes), else it moves rigidly (6).
  Preconditioner(Kind kind, int block_cells, bool affine = false);
  ~Preconditioner();
  Preconditioner(Preconditioner&&) noexcept;
  Preconditioner& operator=(Preconditioner&&) noexcept;

  /// Builds the diagonal blocks (elastic blocks plus `inertia_scale` times the mass and inertia,
  /// 1/h^2 for a dynamic step, 0 for statics) and, for two_level, the coarse factor.
  void setup(const Model& m, const GroupLinearisation& lin, double inertia_scale,
             const FreeDofs& free, const HessianOperator& H);
  /// z = M^-1 r for r on the free subspace (CG's residuals are), projected onto it.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z, const FreeDofs& free) const;

  Kind kind() const { return m_kind; }
  int coarse_size() const { return m_kind == Kind::block_jacobi ? 0 : m_coarse.size(); }
  const CoarseSpace& coarse() const { return m_coarse; }
  /// Hessian products spent on the last set-up (probing).
  int setup_products() const { return m_coarse.setup_products(); }
  /// Bytes held: diagonal block inverses or the line factor, prolongation and coarse factor.
  std::size_t memory_bytes() const;

 private:
  void jacobi(const Eigen::VectorXd& r, Eigen::VectorXd& z, const FreeDofs& free) const;
  /// Nonzeros the smoother holds: the line factor's, or the point inverses' entries.
  double smoother_nonzeros() const;

  Kind m_kind;
  std::vector<Matrix6d> m_particle_inv;
  std::vector<Eigen::Matrix3d> m_edge_inv;
  struct Lines;
  std::unique_ptr<Lines> m_lines;
  CoarseSpace m_coarse;
};

}  // namespace pbdwood
