#pragma once
// The finite-element objects of one run that the problem's parts share, held by the problem.
#include <deal.II/base/quadrature.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <mpi.h>

namespace fem_reference {

struct Discretisation {
  MPI_Comm comm;
  const dealii::Mapping<3>& mapping;
  const dealii::DoFHandler<3>& dof_handler;  ///< FESystem(FE_Q or FE_SimplexP(degree), 3)
  const dealii::Quadrature<3>& quadrature;   ///< cell quadrature of assembly and history
  const dealii::Quadrature<2>& face_quadrature;
};

}  // namespace fem_reference
