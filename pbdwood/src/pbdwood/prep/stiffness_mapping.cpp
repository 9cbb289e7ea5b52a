#include "pbdwood/prep/stiffness_mapping.hpp"

#include <algorithm>

namespace pbdwood {

StiffnessSplit default_stiffness_split(const wood::OrthotropicElasticity& e) {
  StiffnessSplit s;
  // A floor keeps every shape-matching axis stiff enough to hold the lattice together if a
  // species' numbers would drive one to zero; 1e-3 E_L is below any wood's transverse modulus.
  const double floor = 1e-3 * e.E_L;
  double kL = 2.0 * (e.G_LR + e.G_LT) - 0.5 * (e.E_R + e.E_T);
  kL = std::clamp(kL, floor, std::min(4.0 * e.G_LR, 4.0 * e.G_LT) - floor);
  const double kR = std::max(4.0 * e.G_LR - kL, floor);
  const double kT = std::max(4.0 * e.G_LT - kL, floor);
  s.shape_matching_moduli = Eigen::Vector3d(kL, kR, kT);
  s.rod_modulus = std::max(e.E_L - kL, floor);
  s.rod_shear_modulus = 0.5 * (e.G_LR + e.G_LT);
  // The coupling ties each rod frame to its particles' orientation; at this stiffness it adds
  // about coupling_fraction / 4 of G_LT to the longitudinal shear (a misfit of gamma/2 per
  // particle in pure shear) and is otherwise a kinematic tie.
  s.coupling_fraction = 0.1;
  return s;
}

Eigen::Vector3d isotropic_group_stiffness(const Eigen::Vector3d& k, const Eigen::Matrix3d& S,
                                          double mass, double density) {
  const double s = S.trace() / 3.0;
  return s > 0 ? Eigen::Vector3d(k * mass / (density * s)) : Eigen::Vector3d::Zero();
}

Eigen::Vector3d per_axis_group_stiffness(const Eigen::Vector3d& k, const Eigen::Matrix3d& S_fibre,
                                         double mass, double density) {
  const Eigen::Vector3d D = S_fibre.diagonal();
  if ((D.array() > 0).all()) {
    auto f = [&](int a, int b) { return 4 * D[a] * D[b] / ((D[a] + D[b]) * (D[a] + D[b])); };
    const double s_LR = (k[0] + k[1]) / f(0, 1), s_LT = (k[0] + k[2]) / f(0, 2);
    const double n_L = 0.5 * (s_LR + s_LT - (k[1] + k[2]));
    const Eigen::Vector3d n(n_L, s_LR - n_L, s_LT - n_L);
    if ((n.array() > 0).all()) return n.cwiseQuotient(D) * (mass / density);
  }
  return isotropic_group_stiffness(k, S_fibre, mass, density);
}

}  // namespace pbdwood
