#pragma once
// The one orthotropic material component that both methods read (pbdwood and fem_reference).
//
// Axes: L (longitudinal, along the fibres), R (radial), T (tangential), a right-handed frame.
// Voigt order used throughout: [L, R, T, RT, LT, LR] with engineering shear strains
// (gamma = 2 eps), so that strain = compliance() * stress.
// Poisson ratios nu_ij: i is the direction of applied stress, j the direction of lateral strain
// (Wood Handbook FPL-GTR-282, ch. 5.1.2). Only nu_LR, nu_LT, nu_RT are stored; the reciprocal
// ones follow from nu_ji = nu_ij E_j / E_i so the compliance is symmetric.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace wood {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Voigt indices in the fibre frame.
enum Voigt : int { vL = 0, vR = 1, vT = 2, vRT = 3, vLT = 4, vLR = 5 };

struct OrthotropicElasticity {
  double E_L = 0, E_R = 0, E_T = 0;        ///< Young's moduli [Pa]
  double G_LR = 0, G_LT = 0, G_RT = 0;     ///< shear moduli [Pa]
  double nu_LR = 0, nu_LT = 0, nu_RT = 0;  ///< major Poisson ratios [-]

  double nu_RL() const { return nu_LR * E_R / E_L; }
  double nu_TL() const { return nu_LT * E_T / E_L; }
  double nu_TR() const { return nu_RT * E_T / E_R; }

  /// 6x6 compliance S (strain = S stress), Voigt order [L,R,T,RT,LT,LR], engineering shear.
  Matrix6d compliance() const;
  /// 6x6 stiffness C = S^-1.
  Matrix6d stiffness() const;
};

/// Clear-wood strengths [Pa]: 0 = parallel to grain, 90 = perpendicular; v = shear in a plane.
struct Strengths {
  double f_t0 = 0, f_c0 = 0, f_t90 = 0, f_c90 = 0;
  double f_vLR = 0, f_vLT = 0, f_vRT = 0;
};

/// Fracture energies per unit crack area [J/m^2]: G_f0 fibres breaking, G_f90 splitting along the
/// grain.
struct FractureEnergies {
  double G_f0 = 0, G_f90 = 0;
};

struct Material {
  std::string name;    ///< preset name, or "custom"
  std::string source;  ///< citation of where the numbers come from
  double density = 0;  ///< [kg/m^3] at the moisture content of the elastic constants
  OrthotropicElasticity elastic;
  Strengths strength;
  FractureEnergies fracture;
};

/// Named species presets (clear wood, 12% moisture). Throws std::out_of_range for an unknown name.
Material material_preset(std::string_view name);
std::vector<std::string> material_preset_names();

/// Physical admissibility: every modulus, strength, energy and the density positive, and the
/// compliance positive definite (equivalently |nu_ij| < sqrt(E_i/E_j) and
/// 1 - nu_LR nu_RL - nu_RT nu_TR - nu_LT nu_TL - 2 nu_RL nu_TR nu_LT > 0; Jones, Mechanics of
/// Composite Materials, 2nd ed., eq. 2.47-2.49). Returns an empty string when admissible, else the
/// name of the first offending key and why, e.g. "nu_LT: ... ".
std::string check_admissible(const Material& m);

}  // namespace wood
