#include "fem_reference/amg_cg_solver.hpp"

#include <deal.II/base/timer.h>

#include <cmath>
#include <stdexcept>

namespace fem_reference {

namespace {
void check(PetscErrorCode ierr, const char* what) {
  if (ierr != 0)
    throw std::runtime_error(std::string("PETSc error ") + std::to_string(ierr) + " in " + what);
}
}  // namespace

AmgCgSolver::AmgCgSolver(MPI_Comm comm, LinearSolverSettings settings)
    : m_comm(comm), m_settings(std::move(settings)) {
  if (m_settings.preconditioner != "gamg" && m_settings.preconditioner != "boomeramg" &&
      m_settings.preconditioner != "mumps")
    throw std::invalid_argument("unknown preconditioner '" + m_settings.preconditioner +
                                "' (gamg, boomeramg or mumps)");
}

AmgCgSolver::~AmgCgSolver() {
  if (m_ksp != nullptr) KSPDestroy(&m_ksp);
}

double AmgCgSolver::setup(dealii::PETScWrappers::MPI::SparseMatrix& A,
                          std::vector<dealii::PETScWrappers::MPI::Vector> modes) {
  dealii::Timer timer(m_comm, true);
  Mat mat = A.petsc_matrix();
  // Block size 3: the DoFs of a node are numbered consecutively by FESystem, and every rank
  // owns whole nodes, so rows come in aligned triples. Failure is harmless (the AMG then
  // aggregates single DoFs), so the error code is deliberately ignored.
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  MatSetBlockSize(mat, 3);
  PetscPopErrorHandler();

  Mat factored = nullptr;
  if (direct() && m_ksp != nullptr)
    check(KSPGetOperators(m_ksp, &factored, nullptr), "KSPGetOperators");
  if (factored == mat) {
    // The same matrix object again (the next Newton iteration of the damage model): refactor the
    // new values and keep MUMPS's ordering and symbolic analysis, which PCSetUp redoes only when
    // the nonzero pattern has changed. The reuse flag is lifted for this one PCSetUp.
    PC pc;
    check(KSPGetPC(m_ksp, &pc), "KSPGetPC");
    check(KSPSetReusePreconditioner(m_ksp, PETSC_FALSE), "KSPSetReusePreconditioner");
    check(KSPSetOperators(m_ksp, mat, mat), "KSPSetOperators");
    check(PCSetUp(pc), "PCSetUp(lu)");
    check(KSPSetReusePreconditioner(m_ksp, PETSC_TRUE), "KSPSetReusePreconditioner");
    m_setup_s = timer.wall_time();
    return m_setup_s;
  }
  if (m_settings.preconditioner == "gamg" && !modes.empty()) {
    // MatNullSpaceCreate requires an orthonormal basis: modified Gram-Schmidt.
    for (std::size_t i = 0; i < modes.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) modes[i].add(-(modes[i] * modes[j]), modes[j]);
      modes[i] /= modes[i].l2_norm();
    }
    std::vector<Vec> vecs;
    for (auto& v : modes) vecs.push_back(static_cast<const Vec&>(v));
    MatNullSpace nsp;
    check(MatNullSpaceCreate(m_comm, PETSC_FALSE, static_cast<PetscInt>(vecs.size()), vecs.data(),
                             &nsp),
          "MatNullSpaceCreate");
    check(MatSetNearNullSpace(mat, nsp), "MatSetNearNullSpace");
    check(MatNullSpaceDestroy(&nsp), "MatNullSpaceDestroy");
  }

  if (m_ksp != nullptr) KSPDestroy(&m_ksp);
  check(KSPCreate(m_comm, &m_ksp), "KSPCreate");
  check(KSPSetOperators(m_ksp, mat, mat), "KSPSetOperators");
  PC pc;
  check(KSPGetPC(m_ksp, &pc), "KSPGetPC");
  if (direct()) {
    // The LU factors applied with iterative refinement (Richardson on the true residual, at most
    // k_refinements passes, stopping at relative_tolerance): one pass is the plain direct solve;
    // the next ones recover the digits that pivoting loses when the tangent is nearly singular
    // (a crushing plateau, softening). solve() then checks the true residual.
    check(KSPSetType(m_ksp, KSPRICHARDSON), "KSPSetType(richardson)");
    check(KSPSetNormType(m_ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
    check(KSPSetTolerances(m_ksp, m_settings.relative_tolerance, 0.0, PETSC_DEFAULT, k_refinements),
          "KSPSetTolerances");
    check(PCSetType(pc, PCLU), "PCSetType(lu)");
    check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType(mumps)");
    // As for AMG: refactor only at the next setup(), not whenever the values are reassembled.
    check(KSPSetReusePreconditioner(m_ksp, PETSC_TRUE), "KSPSetReusePreconditioner");
    check(KSPSetFromOptions(m_ksp), "KSPSetFromOptions");
    check(KSPSetUp(m_ksp), "KSPSetUp");
    check(PCSetUp(pc), "PCSetUp(lu)");
    m_setup_s = timer.wall_time();
    return m_setup_s;
  }
  check(KSPSetType(m_ksp, KSPCG), "KSPSetType");
  check(KSPSetNormType(m_ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  check(KSPSetTolerances(m_ksp, m_settings.relative_tolerance, 0.0, PETSC_DEFAULT,
                         static_cast<PetscInt>(m_settings.max_iterations)),
        "KSPSetTolerances");
  check(KSPSetInitialGuessNonzero(m_ksp, PETSC_TRUE), "KSPSetInitialGuessNonzero");
  // The hierarchy is rebuilt only by the next setup(), even if the matrix values are assembled
  // again in between (the elastic tangent does not change between load steps).
  check(KSPSetReusePreconditioner(m_ksp, PETSC_TRUE), "KSPSetReusePreconditioner");
  if (m_settings.preconditioner == "gamg") {
    check(PCSetType(pc, PCGAMG), "PCSetType(gamg)");
    check(PCGAMGSetType(pc, PCGAMGAGG), "PCGAMGSetType");
  } else {
    check(PCSetType(pc, PCHYPRE), "PCSetType(hypre)");
    check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
    // Systems AMG for 3D elasticity: strong threshold 0.5 as hypre recommends in 3D, nodal
    // coarsening over the block of 3 with the unknown-based interpolation.
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_strong_threshold", "0.5");
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_nodal_coarsen", "6");
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_vec_interp_variant", "3");
  }
  check(KSPSetFromOptions(m_ksp), "KSPSetFromOptions");
  check(KSPSetUp(m_ksp), "KSPSetUp");
  check(PCSetUp(pc), "PCSetUp");
  m_setup_s = timer.wall_time();
  return m_setup_s;
}

LinearSolveInfo AmgCgSolver::solve(dealii::PETScWrappers::MPI::Vector& x,
                                   const dealii::PETScWrappers::MPI::Vector& b) {
  if (m_ksp == nullptr) throw std::logic_error("AmgCgSolver::solve before setup");
  dealii::Timer timer(m_comm, true);
  check(KSPSolve(m_ksp, static_cast<const Vec&>(b), static_cast<const Vec&>(x)), "KSPSolve");
  KSPConvergedReason reason;
  check(KSPGetConvergedReason(m_ksp, &reason), "KSPGetConvergedReason");
  PetscInt its = 0;
  check(KSPGetIterationNumber(m_ksp, &its), "KSPGetIterationNumber");
  if (direct()) {
    // The Newton direction needs ||b - A x|| <= eta ||b|| with a forcing term eta < 1 to keep
    // Newton's convergence (inexact Newton, Dembo, Eisenstat & Steihaug 1982, SIAM J. Numer.
    // Anal. 19:400; Eisenstat & Walker 1996, SIAM J. Sci. Comput. 17:16, allow eta up to 0.9).
    // With eta = k_direct_forcing each Newton iteration still gains four digits at least, so the
    // Newton tolerance (1e-8 of the step's first residual) costs at most one iteration more. Worse
    // is a singular or badly pivoted factorisation: reported, not returned.
    Mat mat;
    check(KSPGetOperators(m_ksp, &mat, nullptr), "KSPGetOperators");
    Vec r;
    check(VecDuplicate(static_cast<const Vec&>(b), &r), "VecDuplicate");
    check(MatMult(mat, static_cast<const Vec&>(x), r), "MatMult");
    check(VecAYPX(r, -1.0, static_cast<const Vec&>(b)), "VecAYPX");
    PetscReal rn = 0, bn = 0;
    check(VecNorm(r, NORM_2, &rn), "VecNorm");
    check(VecNorm(static_cast<const Vec&>(b), NORM_2, &bn), "VecNorm");
    check(VecDestroy(&r), "VecDestroy");
    if (!std::isfinite(rn) || rn > k_direct_forcing * bn)
      throw std::runtime_error("MUMPS LU solve failed: relative residual " +
                               std::to_string(bn > 0 ? rn / bn : rn));
    LinearSolveInfo info;
    info.iterations = static_cast<unsigned int>(its);
    info.setup_s = m_setup_s;
    info.solve_s = timer.wall_time();
    return info;
  }
  if (reason < 0)
    throw std::runtime_error("CG+" + m_settings.preconditioner + " did not converge (reason " +
                             std::to_string(static_cast<int>(reason)) + ") after " +
                             std::to_string(its) + " iterations");
  LinearSolveInfo info;
  info.iterations = static_cast<unsigned int>(its);
  info.setup_s = m_setup_s;
  info.solve_s = timer.wall_time();
  return info;
}

void AmgCgSolver::precondition(const dealii::PETScWrappers::MPI::Vector& r,
                               dealii::PETScWrappers::MPI::Vector& z) const {
  if (m_ksp == nullptr) throw std::logic_error("AmgCgSolver::precondition before setup");
  PC pc;
  check(KSPGetPC(m_ksp, &pc), "KSPGetPC");
  check(PCApply(pc, static_cast<const Vec&>(r), static_cast<const Vec&>(z)), "PCApply");
}

}  // namespace fem_reference
