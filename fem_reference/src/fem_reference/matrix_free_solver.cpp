#include "fem_reference/matrix_free_solver.hpp"

#include <deal.II/base/mg_level_object.h>
#include <deal.II/base/timer.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/precondition.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/multigrid/mg_coarse.h>
#include <deal.II/multigrid/mg_matrix.h>
#include <deal.II/multigrid/mg_smoother.h>
#include <deal.II/multigrid/mg_transfer_global_coarsening.h>
#include <deal.II/multigrid/multigrid.h>
#include <petscvec.h>

#include <stdexcept>
#include <string>

#include "fem_reference/rigid_body_modes.hpp"

namespace fem_reference {

using namespace dealii;
using VectorType = LinearAlgebra::distributed::Vector<double>;

namespace {

void copy_owned(const PETScWrappers::MPI::Vector& from, VectorType& to) {
  const PetscScalar* a = nullptr;
  PetscInt n = 0;
  VecGetLocalSize(static_cast<const Vec&>(from), &n);
  if (static_cast<unsigned int>(n) != to.locally_owned_size())
    throw std::logic_error("matrix-free solver: PETSc and deal.II partitions differ");
  VecGetArrayRead(static_cast<const Vec&>(from), &a);
  for (PetscInt i = 0; i < n; ++i) to.local_element(static_cast<unsigned int>(i)) = a[i];
  VecRestoreArrayRead(static_cast<const Vec&>(from), &a);
}

void copy_owned(const VectorType& from, PETScWrappers::MPI::Vector& to) {
  PetscScalar* a = nullptr;
  PetscInt n = 0;
  VecGetLocalSize(static_cast<const Vec&>(to), &n);
  if (static_cast<unsigned int>(n) != from.locally_owned_size())
    throw std::logic_error("matrix-free solver: PETSc and deal.II partitions differ");
  VecGetArray(static_cast<const Vec&>(to), &a);
  for (PetscInt i = 0; i < n; ++i) a[i] = from.local_element(static_cast<unsigned int>(i));
  VecRestoreArray(static_cast<const Vec&>(to), &a);
}

/// One GAMG V-cycle on the assembled Q1 matrix: the coarse level of the multigrid (and, for
/// p = 1, the preconditioner itself).
class GamgCycle : public MGCoarseGridBase<VectorType> {
 public:
  GamgCycle(const AmgCgSolver& amg, const AffineConstraints<double>& constraints,
            const IndexSet& owned, MPI_Comm comm)
      : m_amg(amg), m_constraints(constraints), m_r(owned, comm), m_z(owned, comm) {}
  void operator()(const unsigned int, VectorType& dst, const VectorType& src) const override {
    vmult(dst, src);
  }
  void vmult(VectorType& dst, const VectorType& src) const {
    copy_owned(src, m_r);
    m_amg.precondition(m_r, m_z);
    copy_owned(m_z, dst);
    // Constrained rows are decoupled in the matrix and their defect is zero; keep them exactly 0.
    m_constraints.set_zero(dst);
  }

 private:
  const AmgCgSolver& m_amg;
  const AffineConstraints<double>& m_constraints;
  mutable PETScWrappers::MPI::Vector m_r, m_z;
};

/// Homogeneous copy of the Dirichlet constraints (only which DoFs are constrained).
AffineConstraints<double> homogeneous(const AffineConstraints<double>& in,
                                      const IndexSet& relevant) {
  AffineConstraints<double> out;
  out.reinit(relevant);
  for (const auto& line : in.get_lines()) {
    if (!line.entries.empty())
      throw std::invalid_argument(
          "matrix-free solver: constraints with entries (hanging nodes, linear constraints) are "
          "not supported");
    out.add_line(line.index);
  }
  out.close();
  return out;
}

}  // namespace

struct MatrixFreeSolver::Impl {
  virtual ~Impl() = default;
  virtual unsigned int solve(VectorType& x, const VectorType& b, SolverControl& control) = 0;
  virtual void vmult(VectorType& dst, const VectorType& src) const = 0;
  virtual void initialize_vector(VectorType& v) const = 0;
  virtual const AffineConstraints<double>& constraints() const = 0;
};

namespace {

template <int p>
struct Levels final : MatrixFreeSolver::Impl {
  using LevelOperator = MatrixFreeOperators::Base<3, VectorType>;
  using Smoother = PreconditionChebyshev<LevelOperator, VectorType, DiagonalMatrix<VectorType>>;
  using Transfer = MGTransferGlobalCoarsening<3, VectorType>;

  Levels(MPI_Comm comm, const LinearSolverSettings& s) : amg(comm, s) {}

  MatrixFreeSetup setup(const Mapping<3>& mapping, const DoFHandler<3>& dof_handler,
                        const AffineConstraints<double>& dirichlet, const StiffnessField& stiffness,
                        const Point<3>& centre, MPI_Comm comm) {
    MatrixFreeSetup out;
    Timer timer(comm, true);
    IndexSet relevant;
    DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
    fine_constraints = homogeneous(dirichlet, relevant);
    fine.reinit(mapping, dof_handler, fine_constraints, stiffness);
    fine.compute_diagonal();
    out.operator_s = timer.wall_time();
    out.uniform_stiffness = Utilities::MPI::min(fine.uniform_stiffness() ? 1 : 0, comm) == 1;

    timer.restart();
    const DoFHandler<3>* q1 = &dof_handler;
    const AffineConstraints<double>* q1_constraints = &fine_constraints;
    if constexpr (p > 1) {
      // Q1 on the same cells. A Q1 DoF (vertex v, component c) is constrained if the DoF of the
      // fine element at the same vertex and component is: the clamp boxes select nodes, and the
      // vertices are nodes of both. (A box holding fine nodes but no vertex leaves the coarse
      // level less constrained; that only weakens the preconditioner.)
      dof1.reinit(dof_handler.get_triangulation());
      dof1.distribute_dofs(fe1);
      IndexSet relevant1;
      DoFTools::extract_locally_relevant_dofs(dof1, relevant1);
      constraints1.reinit(relevant1);
      const auto& tria = dof_handler.get_triangulation();
      for (const auto& cell : dof_handler.active_cell_iterators()) {
        if (cell->is_artificial()) continue;
        const typename DoFHandler<3>::active_cell_iterator cell1(&tria, cell->level(),
                                                                 cell->index(), &dof1);
        for (const unsigned int v : cell->vertex_indices())
          for (unsigned int c = 0; c < 3; ++c)
            if (fine_constraints.is_constrained(cell->vertex_dof_index(v, c)))
              constraints1.add_line(cell1->vertex_dof_index(v, c));
      }
      constraints1.close();
      coarse_op.reinit(mapping, dof1, constraints1, stiffness);
      coarse_op.compute_diagonal();
      q1 = &dof1;
      q1_constraints = &constraints1;
    }
    out.coarse_dofs = q1->n_dofs();
    {
      IndexSet relevant1;
      DoFTools::extract_locally_relevant_dofs(*q1, relevant1);
      DynamicSparsityPattern dsp(relevant1);
      DoFTools::make_sparsity_pattern(*q1, dsp, *q1_constraints, false);
      SparsityTools::distribute_sparsity_pattern(dsp, q1->locally_owned_dofs(), comm, relevant1);
      A1.reinit(q1->locally_owned_dofs(), q1->locally_owned_dofs(), dsp, comm);
      if constexpr (p > 1)
        coarse_op.assemble_matrix(A1);
      else
        fine.assemble_matrix(A1);
      amg.setup(A1, rigid_body_modes(mapping, *q1, centre, comm));
      coarse = std::make_unique<GamgCycle>(amg, *q1_constraints, q1->locally_owned_dofs(), comm);
    }
    if constexpr (p > 1) {
      ops.resize(0, 1);
      const auto keep = [](LevelOperator*) {};  // the operators are members
      ops[0] = std::shared_ptr<LevelOperator>(&coarse_op, keep);
      ops[1] = std::shared_ptr<LevelOperator>(&fine, keep);
      transfers.resize(0, 1);
      transfers[1].reinit(dof_handler, dof1, fine_constraints, constraints1);
      transfer =
          std::make_unique<Transfer>(transfers, [this](const unsigned int level, VectorType& v) {
            ops[level]->initialize_dof_vector(v);
          });
      // Chebyshev over [lambda_max / 20, 1.2 lambda_max] of D^-1 A, lambda_max from 20 CG
      // iterations (deal.II step-75's settings), of degree 2 rather than step-75's 5: measured
      // on 75 x 8 x 8 Q2 (1 rank, rtol 1e-6), degree 1/2/3/5/8 take 52/33/29/25/23 CG
      // iterations, i.e. 208/198/232/300/414 fine-level operator applications (2 degree + 2 per
      // iteration), and on the 983k-DoF benchmark degree 2 takes 33 iterations against degree
      // 5's 29, at 25 instead of 35 CPU-s per rank (fem_reference/README.md).
      MGLevelObject<typename Smoother::AdditionalData> data(0, 1);
      for (unsigned int level = 0; level <= 1; ++level) {
        data[level].preconditioner = ops[level]->get_matrix_diagonal_inverse();
        data[level].smoothing_range = 20.0;
        data[level].degree = 2;
        data[level].eig_cg_n_iterations = 20;
      }
      smoother.initialize(ops, data);
      mg_matrix.initialize(ops);
      mg = std::make_unique<Multigrid<VectorType>>(mg_matrix, *coarse, *transfer, smoother,
                                                   smoother, 0, 1);
      preconditioner =
          std::make_unique<PreconditionMG<3, VectorType, Transfer>>(dof_handler, *mg, *transfer);
    }
    out.preconditioner_s = timer.wall_time();
    return out;
  }

  unsigned int solve(VectorType& x, const VectorType& b, SolverControl& control) override {
    SolverCG<VectorType> cg(control);
    if constexpr (p > 1)
      cg.solve(fine, x, b, *preconditioner);
    else
      cg.solve(fine, x, b, *coarse);
    return control.last_step();
  }
  void vmult(VectorType& dst, const VectorType& src) const override { fine.vmult(dst, src); }
  void initialize_vector(VectorType& v) const override { fine.initialize_dof_vector(v); }
  const AffineConstraints<double>& constraints() const override { return fine_constraints; }

  AffineConstraints<double> fine_constraints;
  ElasticityOperator<p> fine;
  FESystem<3> fe1{FE_Q<3>(1), 3};
  DoFHandler<3> dof1;
  AffineConstraints<double> constraints1;
  ElasticityOperator<1> coarse_op;
  PETScWrappers::MPI::SparseMatrix A1;
  AmgCgSolver amg;
  std::unique_ptr<GamgCycle> coarse;
  MGLevelObject<std::shared_ptr<LevelOperator>> ops;
  MGLevelObject<MGTwoLevelTransfer<3, VectorType>> transfers;
  std::unique_ptr<Transfer> transfer;
  MGSmootherPrecondition<LevelOperator, Smoother, VectorType> smoother;
  mg::Matrix<VectorType> mg_matrix;
  std::unique_ptr<Multigrid<VectorType>> mg;
  std::unique_ptr<PreconditionMG<3, VectorType, Transfer>> preconditioner;
};

}  // namespace

MatrixFreeSolver::MatrixFreeSolver(MPI_Comm comm, LinearSolverSettings settings)
    : m_comm(comm), m_settings(std::move(settings)) {}

MatrixFreeSolver::~MatrixFreeSolver() = default;

MatrixFreeSetup MatrixFreeSolver::setup(const Mapping<3>& mapping, const DoFHandler<3>& dof_handler,
                                        const AffineConstraints<double>& constraints,
                                        const StiffnessField& stiffness, const Point<3>& centre) {
  const unsigned int degree = dof_handler.get_fe().degree;
  m_impl.reset();
  if (degree == 1) {
    auto levels = std::make_unique<Levels<1>>(m_comm, m_settings);
    const MatrixFreeSetup s =
        levels->setup(mapping, dof_handler, constraints, stiffness, centre, m_comm);
    m_impl = std::move(levels);
    return s;
  }
  if (degree == 2) {
    auto levels = std::make_unique<Levels<2>>(m_comm, m_settings);
    const MatrixFreeSetup s =
        levels->setup(mapping, dof_handler, constraints, stiffness, centre, m_comm);
    m_impl = std::move(levels);
    return s;
  }
  throw std::invalid_argument("matrix-free solver: degree " + std::to_string(degree) +
                              " not instantiated (1 or 2)");
}

LinearSolveInfo MatrixFreeSolver::solve(PETScWrappers::MPI::Vector& x,
                                        const PETScWrappers::MPI::Vector& b) {
  if (!m_impl) throw std::logic_error("MatrixFreeSolver::solve before setup");
  Timer timer(m_comm, true);
  VectorType xv, bv;
  m_impl->initialize_vector(xv);
  m_impl->initialize_vector(bv);
  copy_owned(x, xv);
  copy_owned(b, bv);
  // The operator is the identity on constrained rows, where b is zero: start there at zero.
  m_impl->constraints().set_zero(xv);
  SolverControl control(m_settings.max_iterations, m_settings.relative_tolerance * bv.l2_norm(),
                        false, false);
  LinearSolveInfo info;
  try {
    info.iterations = m_impl->solve(xv, bv, control);
  } catch (const SolverControl::NoConvergence& e) {
    throw std::runtime_error("CG + p-multigrid did not converge after " +
                             std::to_string(e.last_step) + " iterations (residual " +
                             std::to_string(e.last_residual) + ")");
  }
  copy_owned(xv, x);
  x.compress(VectorOperation::insert);
  info.solve_s = timer.wall_time();
  return info;
}

void MatrixFreeSolver::vmult(PETScWrappers::MPI::Vector& dst,
                             const PETScWrappers::MPI::Vector& src) const {
  if (!m_impl) throw std::logic_error("MatrixFreeSolver::vmult before setup");
  VectorType s, d;
  m_impl->initialize_vector(s);
  m_impl->initialize_vector(d);
  copy_owned(src, s);
  m_impl->vmult(d, s);
  copy_owned(d, dst);
  dst.compress(VectorOperation::insert);
}

}  // namespace fem_reference
