#pragma once
// The simulation model: particle, group and rod state plus the handles that drive it.
// Built once from a scene (prep/lattice_builder.hpp); the solver (solver/solver.hpp) advances it.
#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <vector>

#include "pbdwood/model/particles.hpp"
#include "pbdwood/model/rods.hpp"
#include "pbdwood/model/shape_matching_groups.hpp"
#include "wood/material.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// A support or load acting on a set of particles (a region of the scene).
///  - clamp: the particles are kinematic (inverse mass and inertia 0) and stay at rest;
///  - roller: the particles keep their mass; only n . (x - X) = 0 is imposed, a hard constraint
///    projected after every sweep (Solver::project), so they slide freely normal to n and turn;
///  - force: a total force spread evenly over the particles;
///  - displacement prescribing every component: the particles are kinematic and follow the
///    prescribed displacement;
///  - displacement prescribing some components (`components`): the particles keep their mass and
///    inertia; only e_c . (x - X) = ramp(t) value_c is imposed for each prescribed world axis c,
///    as a roller imposes its normal, so they slide freely along the other axes and turn.
struct Handle {
  enum class Kind { clamp, roller, force, displacement };
  std::string name;
  Kind kind = Kind::clamp;
  std::vector<int> particles;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();   ///< total force [N] or displacement [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< roller: the fixed direction (unit)
  /// displacement: the prescribed world components (wood::Load::components).
  wood::Components components = wood::k_all_components;
  double ramp_s = 0;
  double ramp_factor(double t) const { return ramp_s > 0 ? std::min(t / ramp_s, 1.0) : 1.0; }
  /// True if the handle prescribes world component i of its particles' motion (0 = x, 1 = y,
  /// 2 = z): a displacement load's chosen components.
  bool prescribes(int i) const { return components[static_cast<std::size_t>(i)]; }
  /// A displacement load that leaves some component free.
  bool partial() const {
    return kind == Kind::displacement && components != wood::k_all_components;
  }
  /// Whether the particles are kinematic (inverse mass 0), their motion prescribed.
  bool kinematic() const {
    return kind == Kind::clamp || (kind == Kind::displacement && !partial());
  }
  bool support() const { return kind == Kind::clamp || kind == Kind::roller; }
};

/// Half-space n.x >= offset that particles (spheres of their radius) may not enter.
struct GroundPlane {
  bool enabled = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;  ///< [m]
};

/// How the material constants were split between rods and shape matching (prep/stiffness_mapping).
struct StiffnessSplit {
  Eigen::Vector3d shape_matching_moduli = Eigen::Vector3d::Zero();  ///< k_L, k_R, k_T [Pa]
  double rod_modulus = 0;        ///< axial/bending modulus carried by the rods [Pa]
  double rod_shear_modulus = 0;  ///< torsion modulus of the rods [Pa]
  double coupling_fraction = 0;  ///< coupling stiffness as a fraction of G_LT V per radian^2
};

struct Model {
  Particles particles;
  ShapeMatchingGroups groups;
  RodSet rods;
  std::vector<Handle> handles;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  GroundPlane ground;
  wood::Material material;
  StiffnessSplit split;
  Eigen::Vector3d cell_size = Eigen::Vector3d::Zero();  ///< lattice spacing along L, R, T [m]
  /// The fibre frame at rest, world from fibre (uniform fields; curved fields come with
  /// preprocessing): R(fibre_frame) has columns L, R, T.
  Eigen::Quaterniond fibre_frame = Eigen::Quaterniond::Identity();
};

}  // namespace pbdwood
