#pragma once
// Matrix-free operator of small-strain orthotropic elasticity (deal.II step-37 / step-75
// lineage):
//   (A u)_i = int eps(phi_i) : C(x) : eps(u) dV,
// evaluated cell by cell with sum factorisation (FEEvaluation, FESystem(FE_Q(degree), 3), Gauss
// quadrature with degree + 1 points per direction, as the assembled path), never storing a
// matrix. C(x) is the world-frame stiffness of the assembled path (constitutive.hpp, voigt.hpp:
// the material stiffness rotated by the fibre frame at x), given as a function of the point.
// Homogeneous Dirichlet constraints act inside the operator (MatrixFreeOperators::Base: the
// constrained rows and columns are the identity), which is what the Newton increment solve needs
// after the prescribed jump is put into the iterate (orthotropic_problem.cpp).
//
// Storage of C: one SymmetricTensor<4,3> per cell batch and quadrature point (36 numbers: deal.II
// keeps the 6x6 Voigt block in full; 21 are unique), or a single one when the field is uniform
// (every point's C equal, checked over all ranks): then the operator stores nothing per point.
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/table.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/matrix_free/fe_evaluation.h>
#include <deal.II/matrix_free/matrix_free.h>
#include <deal.II/matrix_free/operators.h>

#include <functional>
#include <memory>

namespace fem_reference {

/// World-frame stiffness at a point [Pa].
using StiffnessField = std::function<dealii::SymmetricTensor<4, 3>(const dealii::Point<3>&)>;

template <int degree, typename Number = double>
class ElasticityOperator
    : public dealii::MatrixFreeOperators::Base<3,
                                               dealii::LinearAlgebra::distributed::Vector<Number>> {
 public:
  using VectorType = dealii::LinearAlgebra::distributed::Vector<Number>;
  using Base = dealii::MatrixFreeOperators::Base<3, VectorType>;
  using Evaluation = dealii::FEEvaluation<3, degree, degree + 1, 3, Number>;

  /// `dof_handler` must hold FESystem(FE_Q(degree), 3); `constraints` are the homogeneous
  /// Dirichlet constraints of its locally relevant DoFs. Both must outlive the operator.
  void reinit(const dealii::Mapping<3>& mapping, const dealii::DoFHandler<3>& dof_handler,
              const dealii::AffineConstraints<Number>& constraints,
              const StiffnessField& stiffness);

  /// Jacobi diagonal for the Chebyshev smoother; constrained entries 1. Computed directly,
  /// A_ii = sum_q grad phi_a . C^(cc) grad phi_a JxW for DoF i = (scalar function a, component
  /// c), C^(cd)_kl = C_ckdl, with FEValues: ~10x fewer operations than
  /// MatrixFreeTools::compute_diagonal, which applies the cell operator to each of the 81 unit
  /// vectors of a Q2 cell.
  void compute_diagonal() override;
  /// The same diagonal by MatrixFreeTools::compute_diagonal (tests: the two must agree).
  void compute_diagonal_by_unit_vectors(VectorType& diagonal) const;

  /// The same operator as an assembled sparse matrix (for the coarse level of the multigrid,
  /// where it is cheap: MatrixFreeTools::compute_matrix); `matrix` must have the sparsity of
  /// the DoF handler with the constraints. Constrained rows get a positive diagonal entry.
  void assemble_matrix(dealii::PETScWrappers::MPI::SparseMatrix& matrix) const;

  bool uniform_stiffness() const { return m_uniform; }
  const dealii::MatrixFree<3, Number>& matrix_free() const { return *m_data; }
  /// Bytes of the stored stiffness and of deal.II's MatrixFree data.
  std::size_t memory_consumption() const;

 private:
  void apply_add(VectorType& dst, const VectorType& src) const override;
  void cell_range(const dealii::MatrixFree<3, Number>& mf, VectorType& dst, const VectorType& src,
                  const std::pair<unsigned int, unsigned int>& cells) const;
  /// sigma = C : eps at every quadrature point of the cell batch `phi` is on, in place.
  void quadrature_kernel(Evaluation& phi) const;
  void local_cell(Evaluation& phi) const;

  std::shared_ptr<dealii::MatrixFree<3, Number>> m_data;
  const dealii::AffineConstraints<Number>* m_constraints = nullptr;
  const dealii::Mapping<3>* m_mapping = nullptr;
  const dealii::DoFHandler<3>* m_dof_handler = nullptr;
  StiffnessField m_stiffness;
  bool m_uniform = true;
  dealii::SymmetricTensor<4, 3, dealii::VectorizedArray<Number>> m_C_uniform;
  /// [cell batch][quadrature point]; empty when m_uniform.
  dealii::Table<2, dealii::SymmetricTensor<4, 3, dealii::VectorizedArray<Number>>> m_C;
};

extern template class ElasticityOperator<1, double>;
extern template class ElasticityOperator<2, double>;

}  // namespace fem_reference
