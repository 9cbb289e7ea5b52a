#pragma once
// The time series that matters, in HDF5: /time, /kinetic_energy, /elastic_energy,
// /external_work (n), and per handle /handles/NAME/displacement and /reaction_force (n x 3),
// in SI units (attribute "unit" on every dataset); with the global solver also
// /solver/newton_iterations, /solver/krylov_iterations and /solver/relative_residual (n: per
// frame, summed over its steps, the residual the frame's worst; 0 for the initial sample).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace pbdwood {

class Hdf5Series {
 public:
  explicit Hdf5Series(std::vector<std::string> handle_names);
  void add(double time, double kinetic, double elastic, double external_work,
           const std::vector<Eigen::Vector3d>& displacement,
           const std::vector<Eigen::Vector3d>& reaction);
  /// The global solver's per-frame convergence, one entry per add() after the first.
  void set_convergence(const std::vector<int>& newton, const std::vector<int>& krylov,
                       const std::vector<double>& residual);
  void write(const std::filesystem::path& file) const;
  std::size_t size() const { return m_time.size(); }

 private:
  std::vector<std::string> m_names;
  std::vector<double> m_time, m_kinetic, m_elastic, m_work;
  std::vector<std::vector<double>> m_displacement, m_reaction;  ///< per handle, 3 per sample
  std::vector<double> m_newton, m_krylov, m_residual;
};

}  // namespace pbdwood
