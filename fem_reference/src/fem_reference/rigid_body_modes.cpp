#include "fem_reference/rigid_body_modes.hpp"

#include <deal.II/base/quadrature.h>
#include <deal.II/fe/fe_values.h>

namespace fem_reference {

using namespace dealii;

std::vector<PETScWrappers::MPI::Vector> rigid_body_modes(const Mapping<3>& mapping,
                                                         const DoFHandler<3>& dof_handler,
                                                         const Point<3>& centre, MPI_Comm comm) {
  const IndexSet& owned = dof_handler.locally_owned_dofs();
  std::vector<PETScWrappers::MPI::Vector> modes(6);
  for (auto& m : modes) m.reinit(owned, comm);
  const auto& fe = dof_handler.get_fe();
  const Quadrature<3> support_q(fe.get_unit_support_points());
  FEValues<3> fe_values(mapping, fe, support_q, update_quadrature_points);
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i) {
      if (!owned.is_element(dofs[i])) continue;
      const Tensor<1, 3> x = fe_values.quadrature_point(i) - centre;
      const unsigned int comp = fe.system_to_component_index(i).first;
      modes[comp](dofs[i]) = 1.0;
      // Rotation about axis a: u = e_a x (x - c).
      const double rot[3][3] = {{0, -x[2], x[1]}, {x[2], 0, -x[0]}, {-x[1], x[0], 0}};
      for (unsigned int a = 0; a < 3; ++a) modes[3 + a](dofs[i]) = rot[a][comp];
    }
  }
  for (auto& m : modes) m.compress(VectorOperation::insert);
  return modes;
}

}  // namespace fem_reference
