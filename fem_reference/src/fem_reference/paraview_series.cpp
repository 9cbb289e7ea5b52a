#include "fem_reference/paraview_series.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <fstream>

#include "fem_reference/voigt.hpp"

namespace fem_reference {

using namespace dealii;

namespace {

struct CellFields {
  std::vector<Vector<float>> stress, damage, plastic_strain;
  Vector<float> failed_mode, subdomain;
};

// Cell averages of the committed stress (material frame), damage and plastic strain (material
// frame), and the failed mode.
CellFields cell_fields(const DoFHandler<3>& dof_handler, const PointHistoryStorage& history) {
  const unsigned int n = dof_handler.get_triangulation().n_active_cells();
  CellFields out{std::vector<Vector<float>>(6, Vector<float>(n)),
                 std::vector<Vector<float>>(n_modes, Vector<float>(n)),
                 std::vector<Vector<float>>(3, Vector<float>(n)), Vector<float>(n),
                 Vector<float>(n)};
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    const unsigned int c = cell->active_cell_index();
    out.subdomain(c) = static_cast<float>(cell->subdomain_id());
    const auto data = history.get_data(cell);
    SymmetricTensor<2, 3> mean;
    for (const auto& d : data) mean += to_material_frame(d->committed.stress, d->committed.Q);
    mean /= static_cast<double>(data.size());
    double largest = 0;
    int mode = -1;
    for (const auto& d : data)
      for (unsigned int a = 0; a < 3; ++a)
        out.plastic_strain[a](c) +=
            static_cast<float>(d->committed.plastic_strain[a] / static_cast<double>(data.size()));
    for (const auto& d : data)
      for (int m = 0; m < n_modes; ++m) {
        out.damage[m](c) +=
            static_cast<float>(d->committed.d[m] / static_cast<double>(data.size()));
        if (d->committed.d[m] > largest) {
          largest = d->committed.d[m];
          mode = m;
        }
      }
    out.failed_mode(c) = static_cast<float>(mode);
    const wood::Vector6d v = stress_to_voigt(mean);
    for (unsigned int k = 0; k < 6; ++k) out.stress[k](c) = static_cast<float>(v(k));
  }
  return out;
}

}  // namespace

ParaviewSeries::ParaviewSeries(std::filesystem::path dir, const unsigned int degree,
                               const Discretisation& disc)
    : m_dir(std::move(dir)), m_degree(degree), m_disc(disc) {}

void ParaviewSeries::write(const unsigned int step, const double time,
                           const PETScWrappers::MPI::Vector& ghosted,
                           const PointHistoryStorage& history) {
  if (m_dir.empty()) return;
  DataOut<3> data_out;
  data_out.attach_dof_handler(m_disc.dof_handler);
  const std::vector<std::string> names(3, "displacement");
  const std::vector<DataComponentInterpretation::DataComponentInterpretation> interpretation(
      3, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(ghosted, names, DataOut<3>::type_dof_data, interpretation);

  static constexpr const char* stress_names[6] = {"sigma_LL", "sigma_RR", "sigma_TT",
                                                  "sigma_RT", "sigma_LT", "sigma_LR"};
  const CellFields fields = cell_fields(m_disc.dof_handler, history);
  for (unsigned int k = 0; k < 6; ++k)
    data_out.add_data_vector(fields.stress[k], stress_names[k], DataOut<3>::type_cell_data);
  for (unsigned int m = 0; m < n_modes; ++m)
    data_out.add_data_vector(fields.damage[m], mode_names[m], DataOut<3>::type_cell_data);
  for (unsigned int a = 0; a < 3; ++a)
    data_out.add_data_vector(fields.plastic_strain[a], plastic_strain_names[a],
                             DataOut<3>::type_cell_data);
  data_out.add_data_vector(fields.failed_mode, "failed_mode", DataOut<3>::type_cell_data);
  data_out.add_data_vector(fields.subdomain, "subdomain", DataOut<3>::type_cell_data);

  DataOutBase::VtkFlags flags;
  flags.time = time;
  flags.cycle = step;
  flags.compression_level = DataOutBase::VtkFlags::ZlibCompressionLevel::best_speed;
  data_out.set_flags(flags);
  data_out.build_patches(m_disc.mapping, m_degree);
  const std::string pvtu =
      data_out.write_vtu_with_pvtu_record(m_dir.string() + "/", "solution", step, m_disc.comm, 4);
  m_times_and_names.emplace_back(time, pvtu);
  if (Utilities::MPI::this_mpi_process(m_disc.comm) == 0) {
    std::ofstream pvd(m_dir / "series.pvd");
    DataOutBase::write_pvd_record(pvd, m_times_and_names);
  }
}

}  // namespace fem_reference
