#pragma once
// Conjugate gradients preconditioned by algebraic multigrid, on PETSc objects owned by deal.II.
//
// Default preconditioner: PETSc's smoothed-aggregation AMG (PCGAMG) given the six rigid-body modes
// as near-null space and block size 3 (the three components of a node aggregate together).
// Why: smoothed aggregation interpolates exactly the modes it is given, and the rigid-body
// modes are the near-kernel of elasticity; classical AMG (hypre BoomerAMG) without them
// interpolates only the translations, which costs iterations on slender, strongly orthotropic
// beams (E_L / G_RT ~ 300 for spruce). BoomerAMG with nodal coarsening is kept selectable for
// comparison (preconditioner = "boomeramg"). PETSc options (PETSC_OPTIONS or the command line)
// still override everything, as PCSetFromOptions is called last.
//
// preconditioner = "mumps" is a sparse direct solve instead, for small problems: LU
// factorisation by MUMPS (Amestoy et al. 2001, SIAM J. Matrix Anal. Appl.
// 23:15) through PETSc (PCLU, with iterative refinement by KSPRICHARDSON), refactored at every
// setup() (numerically only, while the matrix object is the same: the ordering and symbolic
// analysis are kept). It needs no symmetry or definiteness, so it also takes a softening tangent,
// and on the damage runs' small meshes (10^3..10^5 DoFs) one factorisation costs less than one GAMG
// set-up (fem_reference/README.md, "Linear solver").
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <mpi.h>
#include <petscksp.h>

#include <string>
#include <vector>

namespace fem_reference {

struct LinearSolverSettings {
  /// "amg": assembled matrix, CG + AMG (this class); "matrix_free": matrix-free operator with
  /// polynomial multigrid (matrix_free_solver.hpp), elastic runs only. Scene key
  /// fem.linear_solver.
  std::string method = "amg";
  std::string preconditioner = "gamg";  ///< "gamg", "boomeramg" or "mumps" (direct)
  /// CG stops when the true (unpreconditioned) residual ||b - A x||_2 <= rtol ||b||_2.
  double relative_tolerance = 1e-10;
  unsigned int max_iterations = 5000;
};

struct LinearSolveInfo {
  unsigned int iterations = 0;
  double setup_s = 0;  ///< preconditioner set-up (AMG hierarchy) wall time
  double solve_s = 0;  ///< CG wall time
};

/// Direct solve: iterative-refinement passes with the LU factors, and the largest relative
/// residual accepted as a Newton direction (amg_cg_solver.cpp, solve()).
inline constexpr int k_refinements = 4;
inline constexpr double k_direct_forcing = 1e-4;

class AmgCgSolver {
 public:
  AmgCgSolver(MPI_Comm comm, LinearSolverSettings settings);
  ~AmgCgSolver();
  AmgCgSolver(const AmgCgSolver&) = delete;
  AmgCgSolver& operator=(const AmgCgSolver&) = delete;

  /// Attaches the near-null space (orthonormalised here; each vector distributed like the
  /// matrix rows) and builds the preconditioner for A. A must stay alive until the next setup().
  /// Returns the set-up wall time [s].
  double setup(dealii::PETScWrappers::MPI::SparseMatrix& A,
               std::vector<dealii::PETScWrappers::MPI::Vector> near_null_space);

  bool is_set_up() const { return m_ksp != nullptr; }
  /// A direct (LU) solve: exact up to round-off, refined (k_refinements); its iterations are the
  /// refinement passes.
  bool direct() const { return m_settings.preconditioner == "mumps"; }
  /// Whether setup() uses its near-null space (GAMG only; the others ignore it).
  bool uses_near_null_space() const { return m_settings.preconditioner == "gamg"; }

  /// Solves A x = b with x as initial guess, reusing the preconditioner of the last setup(); throws
  /// std::runtime_error if CG does not converge.
  LinearSolveInfo solve(dealii::PETScWrappers::MPI::Vector& x,
                        const dealii::PETScWrappers::MPI::Vector& b);

  /// One application of the preconditioner of the last setup(), z = P^-1 r (one AMG V-cycle):
  /// the coarse level of the matrix-free multigrid.
  void precondition(const dealii::PETScWrappers::MPI::Vector& r,
                    dealii::PETScWrappers::MPI::Vector& z) const;

  const LinearSolverSettings& settings() const { return m_settings; }

 private:
  MPI_Comm m_comm;
  LinearSolverSettings m_settings;
  KSP m_ksp = nullptr;
  double m_setup_s = 0;
};

}  // namespace fem_reference
