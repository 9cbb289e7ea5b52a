#pragma once
// Conjugate gradients on the matrix-free elasticity operator (elasticity_operator.hpp),
// preconditioned by a two-level polynomial multigrid V-cycle (deal.II step-75 lineage):
//   level 1: the operator of degree p >= 2 on the problem's DoFs, Chebyshev(Jacobi) smoothing
//            (Jacobi diagonal computed directly, ElasticityOperator::compute_diagonal), never
//            assembled;
//   level 0: Q1 on the same mesh (p-coarsening Q_p -> Q_1, MGTwoLevelTransfer), assembled
//            (8x fewer DoFs than Q2, 81 nonzeros per row) from the same matrix-free kernel, and
//            one V-cycle of PETSc GAMG with the six rigid-body modes as its coarse "solve".
// Why GAMG on Q1 rather than Trilinos ML: deal.II 9.4's ML interface takes the near-null space
// as 0/1 patterns (translations only), and a slender, strongly orthotropic beam (spruce
// E_L / G_RT ~ 300) needs the rotations (amg_cg_solver.hpp). For p = 1 there is no polynomial
// level: CG on the matrix-free operator, preconditioned by GAMG on its assembled Q1 matrix.
// Vectors: the problem keeps PETSc vectors with the DoF handler's numbering; the solver copies
// the locally owned entries into LinearAlgebra::distributed::Vector (same numbering and
// partition) and back.
#include <deal.II/base/point.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_vector.h>
#include <mpi.h>

#include <memory>

#include "fem_reference/amg_cg_solver.hpp"
#include "fem_reference/elasticity_operator.hpp"

namespace fem_reference {

struct MatrixFreeSetup {
  double operator_s = 0;        ///< MatrixFree data, C per point, fine diagonal [s]
  double preconditioner_s = 0;  ///< Q1 level, transfer, Q1 matrix, GAMG, Chebyshev [s]
  unsigned long long coarse_dofs = 0;
  bool uniform_stiffness = false;
};

class MatrixFreeSolver {
 public:
  MatrixFreeSolver(MPI_Comm comm, LinearSolverSettings settings);
  ~MatrixFreeSolver();
  MatrixFreeSolver(const MatrixFreeSolver&) = delete;
  MatrixFreeSolver& operator=(const MatrixFreeSolver&) = delete;

  /// `constraints`: the Dirichlet constraints of the locally relevant DoFs (their values are
  /// ignored: the operator is homogeneous); no hanging nodes. `centre`: the rotation centre of the
  /// rigid-body modes. The DoF handler and mapping must outlive the solver. Degrees 1 and 2.
  MatrixFreeSetup setup(const dealii::Mapping<3>& mapping, const dealii::DoFHandler<3>& dof_handler,
                        const dealii::AffineConstraints<double>& constraints,
                        const StiffnessField& stiffness, const dealii::Point<3>& centre);
  bool is_set_up() const { return m_impl != nullptr; }

  /// Solves A x = b (x: initial guess; its constrained entries are set to zero), CG stopped at
  /// ||b - A x|| <= rtol ||b||; throws std::runtime_error if it does not converge.
  LinearSolveInfo solve(dealii::PETScWrappers::MPI::Vector& x,
                        const dealii::PETScWrappers::MPI::Vector& b);
  /// dst = A src.
  void vmult(dealii::PETScWrappers::MPI::Vector& dst,
             const dealii::PETScWrappers::MPI::Vector& src) const;

  struct Impl;

 private:
  MPI_Comm m_comm;
  LinearSolverSettings m_settings;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace fem_reference
