#pragma once
// The ParaView series of a run (deal.II's MPI output pattern, step-40): one
// solution_NNNN.pvtu + .vtu per load step and series.pvd over all of them, in `dir`. Fields: the
// displacement, the cell means of the stress in the material frame (sigma_LL ... sigma_LR) and
// of the damage per mode (d_ft, d_mt, d_ms), of the plastic (crushing) strain along the material
// axes (eps_p_L, eps_p_R, eps_p_T), the mode with the largest damage at any point of the cell
// (failed_mode: 0 ft, 1 mt, 2 ms, -1 none) and the rank owning the cell.
#include <deal.II/lac/petsc_vector.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "fem_reference/discretisation.hpp"
#include "fem_reference/quadrature_point_data.hpp"

namespace fem_reference {

class ParaviewSeries {
 public:
  /// `dir` empty: write() does nothing. `degree`: subdivisions of each cell's patches.
  ParaviewSeries(std::filesystem::path dir, unsigned int degree, const Discretisation& disc);
  /// Collective: the record of load step `step` at pseudo time `time`, and series.pvd anew.
  void write(unsigned int step, double time, const dealii::PETScWrappers::MPI::Vector& ghosted,
             const PointHistoryStorage& history);

 private:
  std::filesystem::path m_dir;
  unsigned int m_degree;
  Discretisation m_disc;
  std::vector<std::pair<double, std::string>> m_times_and_names;  // series.pvd records
};

}  // namespace fem_reference
