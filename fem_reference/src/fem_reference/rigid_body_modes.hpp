#pragma once
// The six rigid-body modes of 3D elasticity (three translations, three infinitesimal rotations
// about `centre`) at the support points of the locally owned DoFs of a FESystem(FE_Q(p), 3): the
// near-null space that smoothed-aggregation AMG needs (amg_cg_solver.hpp). deal.II 9.4 has no
// DoFTools::extract_rigid_body_modes, and Trilinos ML's constant_modes take only 0/1 patterns
// (translations), hence this function and PETSc GAMG.
#include <deal.II/base/point.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/petsc_vector.h>
#include <mpi.h>

#include <vector>

namespace fem_reference {

std::vector<dealii::PETScWrappers::MPI::Vector> rigid_body_modes(
    const dealii::Mapping<3>& mapping, const dealii::DoFHandler<3>& dof_handler,
    const dealii::Point<3>& centre, MPI_Comm comm);

}  // namespace fem_reference
