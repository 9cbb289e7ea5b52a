#include "pbdwood/io/hdf5_series.hpp"

#include <hdf5.h>

#include <stdexcept>

namespace pbdwood {

namespace {

void write_dataset(hid_t parent, const std::string& name, const std::vector<double>& data,
                   hsize_t cols, const char* unit, const std::filesystem::path& file) {
  const hsize_t dims[2] = {cols > 0 ? data.size() / cols : 0, cols};
  const int rank = cols == 1 ? 1 : 2;
  hid_t space = H5Screate_simple(rank, dims, nullptr);
  hid_t set = H5Dcreate2(parent, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT);
  bool ok =
      set >= 0 && H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0;
  if (ok) {
    hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, std::string(unit).size() + 1);
    hid_t aspace = H5Screate(H5S_SCALAR);
    hid_t attr = H5Acreate2(set, "unit", str, aspace, H5P_DEFAULT, H5P_DEFAULT);
    ok = attr >= 0 && H5Awrite(attr, str, unit) >= 0;
    if (attr >= 0) H5Aclose(attr);
    H5Sclose(aspace);
    H5Tclose(str);
  }
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  if (!ok) throw std::runtime_error(file.string() + ": HDF5 could not write dataset " + name);
}

}  // namespace

Hdf5Series::Hdf5Series(std::vector<std::string> handle_names)
    : m_names(std::move(handle_names)),
      m_displacement(m_names.size()),
      m_reaction(m_names.size()) {}

void Hdf5Series::add(double time, double kinetic, double elastic, double external_work,
                     const std::vector<Eigen::Vector3d>& displacement,
                     const std::vector<Eigen::Vector3d>& reaction) {
  m_time.push_back(time);
  m_kinetic.push_back(kinetic);
  m_elastic.push_back(elastic);
  m_work.push_back(external_work);
  for (std::size_t k = 0; k < m_names.size(); ++k) {
    m_displacement[k].insert(m_displacement[k].end(), displacement[k].data(),
                             displacement[k].data() + 3);
    m_reaction[k].insert(m_reaction[k].end(), reaction[k].data(), reaction[k].data() + 3);
  }
}

void Hdf5Series::set_convergence(const std::vector<int>& newton, const std::vector<int>& krylov,
                                 const std::vector<double>& residual) {
  m_newton.assign(1, 0.0);
  m_krylov.assign(1, 0.0);
  m_residual.assign(1, 0.0);
  m_newton.insert(m_newton.end(), newton.begin(), newton.end());
  m_krylov.insert(m_krylov.end(), krylov.begin(), krylov.end());
  m_residual.insert(m_residual.end(), residual.begin(), residual.end());
}

void Hdf5Series::write(const std::filesystem::path& file) const {
  hid_t f = H5Fcreate(file.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error(file.string() + ": HDF5 cannot create the file");
  try {
    write_dataset(f, "time", m_time, 1, "s", file);
    write_dataset(f, "kinetic_energy", m_kinetic, 1, "J", file);
    write_dataset(f, "elastic_energy", m_elastic, 1, "J", file);
    write_dataset(f, "external_work", m_work, 1, "J", file);
    hid_t handles = H5Gcreate2(f, "handles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (std::size_t k = 0; k < m_names.size(); ++k) {
      hid_t g = H5Gcreate2(handles, m_names[k].c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      write_dataset(g, "displacement", m_displacement[k], 3, "m", file);
      write_dataset(g, "reaction_force", m_reaction[k], 3, "N", file);
      H5Gclose(g);
    }
    H5Gclose(handles);
    if (!m_newton.empty()) {
      hid_t g = H5Gcreate2(f, "solver", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      write_dataset(g, "newton_iterations", m_newton, 1, "1", file);
      write_dataset(g, "krylov_iterations", m_krylov, 1, "1", file);
      write_dataset(g, "relative_residual", m_residual, 1, "1", file);
      H5Gclose(g);
    }
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  if (H5Fclose(f) < 0) throw std::runtime_error(file.string() + ": HDF5 could not close the file");
}

}  // namespace pbdwood
