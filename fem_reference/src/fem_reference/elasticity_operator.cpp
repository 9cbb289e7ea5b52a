#include "fem_reference/elasticity_operator.hpp"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/matrix_free/tools.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fem_reference {

using namespace dealii;

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::reinit(const Mapping<3>& mapping,
                                                const DoFHandler<3>& dof_handler,
                                                const AffineConstraints<Number>& constraints,
                                                const StiffnessField& stiffness) {
  typename MatrixFree<3, Number>::AdditionalData settings;
  settings.tasks_parallel_scheme = MatrixFree<3, Number>::AdditionalData::none;
  // Quadrature points: for C(x) only (set-up).
  settings.mapping_update_flags = update_gradients | update_JxW_values | update_quadrature_points;
  m_data = std::make_shared<MatrixFree<3, Number>>();
  // Gauss with degree + 1 points per direction, the assembled path's rule (exact stiffness of
  // an affine cell, deal.II step-8).
  m_data->reinit(mapping, dof_handler, constraints, QGauss<1>(degree + 1), settings);
  m_constraints = &constraints;
  m_mapping = &mapping;
  m_dof_handler = &dof_handler;
  m_stiffness = stiffness;
  Base::initialize(m_data);

  // Pass 1: is C the same at every point (uniform fibres)? Pass 2 stores it per point only if
  // not, so a uniform field never allocates the table (36 numbers x 27 points x cells).
  Evaluation phi(*m_data);
  const unsigned int n_batches = m_data->n_cell_batches();
  const auto at = [&](unsigned int cell, unsigned int q, unsigned int lane) {
    phi.reinit(cell);
    const Point<3, VectorizedArray<Number>> p = phi.quadrature_point(q);
    Point<3> x;
    for (unsigned int d = 0; d < 3; ++d) x[d] = p[d][lane];
    return stiffness(x);
  };
  bool have_first = false;
  SymmetricTensor<4, 3> first;
  m_uniform = true;
  for (unsigned int cell = 0; cell < n_batches && m_uniform; ++cell)
    for (unsigned int lane = 0; lane < m_data->n_active_entries_per_cell_batch(cell); ++lane)
      for (unsigned int q = 0; q < phi.n_q_points; ++q) {
        const SymmetricTensor<4, 3> C = at(cell, q, lane);
        if (!have_first) {
          first = C;
          have_first = true;
        } else if (C != first) {
          m_uniform = false;
        }
      }
  const auto copy_lane = [](const SymmetricTensor<4, 3>& C,
                            SymmetricTensor<4, 3, VectorizedArray<Number>>& out,
                            unsigned int lane) {
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = i; j < 3; ++j)
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int l = k; l < 3; ++l) out[i][j][k][l][lane] = C[i][j][k][l];
  };
  m_C.reinit(0, 0);
  m_C_uniform = SymmetricTensor<4, 3, VectorizedArray<Number>>();
  if (m_uniform) {
    for (unsigned int lane = 0; lane < VectorizedArray<Number>::size(); ++lane)
      copy_lane(first, m_C_uniform, lane);
    return;
  }
  m_C.reinit(n_batches, phi.n_q_points);
  for (unsigned int cell = 0; cell < n_batches; ++cell) {
    // Empty lanes of the last batch copy lane 0, so they hold a valid (unused) stiffness.
    for (unsigned int lane = 0; lane < VectorizedArray<Number>::size(); ++lane) {
      const unsigned int src = lane < m_data->n_active_entries_per_cell_batch(cell) ? lane : 0;
      for (unsigned int q = 0; q < phi.n_q_points; ++q)
        copy_lane(at(cell, q, src), m_C(cell, q), lane);
    }
  }
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::quadrature_kernel(Evaluation& phi) const {
  const unsigned int cell = phi.get_current_cell_index();
  for (unsigned int q = 0; q < phi.n_q_points; ++q) {
    // sigma = C : eps(u); the test side eps(phi_i) : sigma is integrate()'s job.
    const SymmetricTensor<2, 3, VectorizedArray<Number>> eps = phi.get_symmetric_gradient(q);
    phi.submit_symmetric_gradient((m_uniform ? m_C_uniform : m_C(cell, q)) * eps, q);
  }
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::local_cell(Evaluation& phi) const {
  phi.evaluate(EvaluationFlags::gradients);
  quadrature_kernel(phi);
  phi.integrate(EvaluationFlags::gradients);
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::cell_range(
    const MatrixFree<3, Number>& mf, VectorType& dst, const VectorType& src,
    const std::pair<unsigned int, unsigned int>& cells) const {
  Evaluation phi(mf);
  for (unsigned int cell = cells.first; cell < cells.second; ++cell) {
    phi.reinit(cell);
    phi.gather_evaluate(src, EvaluationFlags::gradients);
    quadrature_kernel(phi);
    phi.integrate_scatter(EvaluationFlags::gradients, dst);
  }
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::apply_add(VectorType& dst, const VectorType& src) const {
  this->data->cell_loop(&ElasticityOperator::cell_range, this, dst, src);
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::compute_diagonal() {
  this->inverse_diagonal_entries = std::make_shared<DiagonalMatrix<VectorType>>();
  VectorType& diagonal = this->inverse_diagonal_entries->get_vector();
  m_data->initialize_dof_vector(diagonal);
  const FiniteElement<3>& fe = m_dof_handler->get_fe();
  const QGauss<3> quadrature(degree + 1);  // the operator's rule
  FEValues<3> fe_values(*m_mapping, fe, quadrature,
                        update_gradients | update_quadrature_points | update_JxW_values);
  const unsigned int n_dofs = fe.n_dofs_per_cell();
  std::vector<types::global_dof_index> dofs(n_dofs);
  std::vector<unsigned int> comp(n_dofs);
  for (unsigned int i = 0; i < n_dofs; ++i) comp[i] = fe.system_to_component_index(i).first;
  std::vector<double> cell_diagonal(n_dofs);
  for (const auto& cell : m_dof_handler->active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    std::fill(cell_diagonal.begin(), cell_diagonal.end(), 0.0);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const SymmetricTensor<4, 3> C = m_stiffness(fe_values.quadrature_point(q));
      const double JxW = fe_values.JxW(q);
      for (unsigned int i = 0; i < n_dofs; ++i) {
        // The one non-zero component c of shape function i carries the scalar gradient g.
        const unsigned int c = comp[i];
        const Tensor<1, 3> g = fe_values.shape_grad_component(i, q, c);
        double a = 0;
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int l = 0; l < 3; ++l) a += g[k] * C[c][k][c][l] * g[l];
        cell_diagonal[i] += a * JxW;
      }
    }
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < n_dofs; ++i) diagonal(dofs[i]) += cell_diagonal[i];
  }
  diagonal.compress(VectorOperation::add);
  // Constrained rows are identity rows of the operator.
  const IndexSet owned = diagonal.locally_owned_elements();
  for (const auto& line : m_constraints->get_lines())
    if (owned.is_element(line.index)) diagonal(line.index) = 1;
  for (unsigned int i = 0; i < diagonal.locally_owned_size(); ++i) {
    const Number d = diagonal.local_element(i);
    diagonal.local_element(i) = d > Number(0) ? Number(1) / d : Number(1);
  }
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::compute_diagonal_by_unit_vectors(
    VectorType& diagonal) const {
  m_data->initialize_dof_vector(diagonal);
  // MatrixFreeTools::compute_diagonal leaves the constrained rows 0 (the operator's are identity
  // rows, diagonal 1: the test compares the free rows).
  MatrixFreeTools::compute_diagonal(*m_data, diagonal, &ElasticityOperator::local_cell, this);
}

template <int degree, typename Number>
void ElasticityOperator<degree, Number>::assemble_matrix(
    PETScWrappers::MPI::SparseMatrix& matrix) const {
  static_assert(std::is_same_v<Number, double>, "PETSc matrices hold double");
  MatrixFreeTools::compute_matrix(*m_data, *m_constraints, matrix, &ElasticityOperator::local_cell,
                                  this);
}

template <int degree, typename Number>
std::size_t ElasticityOperator<degree, Number>::memory_consumption() const {
  return m_data->memory_consumption() + m_C.memory_consumption();
}

template class ElasticityOperator<1, double>;
template class ElasticityOperator<2, double>;

}  // namespace fem_reference
