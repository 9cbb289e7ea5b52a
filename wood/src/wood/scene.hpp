#pragma once
// One experiment, in SI units, as read from a scene JSON file. Both pbdwood and fem_reference
// read this struct; each method's numerics section is kept apart (pbd, fem) and only the method
// that owns a section interprets its presets.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "wood/fibre_samples.hpp"
#include "wood/material.hpp"
#include "wood/skeleton.hpp"

namespace wood {

/// Raised for every invalid scene; what() is "FILE: KEY: problem", one line.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Axis-aligned box given by two corners (lo <= hi componentwise after parsing).
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
};

struct Geometry {
  enum class Type { box, mesh, skeleton };
  Type type = Type::box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: spans from the origin to size [m]
  std::filesystem::path mesh_file;                 ///< mesh: watertight surface/volume mesh
  double scale = 1.0;  ///< mesh: metres per unit of the file's coordinates
  /// skeleton: the union of the segments' truncated cones (and a ball at every joint), a branch,
  /// a fork or a small tree (wood/skeleton.hpp).
  std::vector<SkeletonSegment> skeleton;
  double mesh_size_m = 0;  ///< skeleton: target edge length of the generated surface [m]
  /// box: axis-aligned boxes of removed material (notches, holes); each has lo < hi on every axis
  /// and overlaps the box with positive volume. fem_reference removes the cells whose centre lies
  /// in one, pbdwood the particles whose lattice position does.
  std::vector<Box> cutouts;
  /// True if x lies in some cutout (closed boxes).
  bool removed(const Eigen::Vector3d& x) const {
    return std::any_of(cutouts.begin(), cutouts.end(), [&](const Box& b) { return b.contains(x); });
  }
};

/// Fibre field.
///  - uniform: the same orthonormal (L, R, T) everywhere, T = L x R.
///  - arc: grain following circles about the line through `center` along the unit `axis` (a
///    curved branch): at x, with r = x - center minus its component along axis,
///    R = r / |r| (radial), L = R x axis (tangent to the circle), T = L x R = axis.
///  - skeleton: grain along the geometry's skeleton, R radial from its pith (skeleton_frame).
///  - file: frames sampled at points, read from a CSV or legacy VTK file and interpolated
///    (fibre_file.hpp, fibre_samples.hpp).
struct FiberField {
  enum class Type { uniform, arc, skeleton, file };
  Type type = Type::uniform;
  Eigen::Vector3d L = Eigen::Vector3d::UnitX();
  Eigen::Vector3d R = Eigen::Vector3d::UnitY();
  Eigen::Vector3d T = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< arc: a point on the axis [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< arc: unit axis of the circles
  std::vector<SkeletonSegment> skeleton;        ///< skeleton: the geometry's (wood/skeleton.hpp)
  std::filesystem::path file;                   ///< file: the samples' file, resolved
  std::shared_ptr<const FibreSamples> samples;  ///< file: the samples, read and checked
  /// Columns L, R, T: maps fibre-frame components to world components. Throws std::domain_error
  /// for an arc field evaluated on its axis, where the radial direction is undefined, and for
  /// samples whose weighted directions cancel at x.
  Eigen::Matrix3d frame_at(const Eigen::Vector3d& x) const {
    Eigen::Matrix3d Q;
    if (type == Type::uniform) {
      Q << L, R, T;
      return Q;
    }
    if (type == Type::skeleton) return skeleton_frame(skeleton, x);
    if (type == Type::file) return samples->frame_at(x);
    const Eigen::Vector3d d = x - center;
    const Eigen::Vector3d r = d - d.dot(axis) * axis;
    if (!(r.norm() > 1e-12 * (1 + d.norm())))
      throw std::domain_error("fibers: arc frame requested on the axis (no radial direction)");
    const Eigen::Vector3d Rx = r.normalized();
    const Eigen::Vector3d Lx = Rx.cross(axis);
    Q << Lx, Rx, axis;
    return Q;
  }
};

/// clamp: every displacement component of the material in the box is fixed.
/// roller: only the component along `normal` is fixed (n . u = 0); the material slides freely in
/// the plane normal to it, as on the rollers of a bending test.
struct Support {
  enum class Type { clamp, roller };
  std::string name;
  Type type = Type::clamp;
  Box box;                     ///< the region, unless physical_group is set
  std::string physical_group;  ///< gmsh physical group name (mesh geometry); empty = box
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< roller only: unit vector
};

/// Which world displacement components (x, y, z) a load prescribes.
using Components = std::array<bool, 3>;
/// All three: what a force load acts in, and the default of a displacement load.
inline constexpr Components k_all_components = {{true, true, true}};

struct Load {
  enum class Type { force, displacement };
  std::string name;
  Type type = Type::force;
  Box box;                     ///< the region, unless physical_group is set
  std::string physical_group;  ///< gmsh physical group name (mesh geometry); empty = box
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  ///< total force [N] or displacement [m]
  double ramp_s = 0;                                ///< linear ramp from 0 to value over ramp_s [s]
  /// displacement only: which world components (x, y, z) the load prescribes. A component that is
  /// not prescribed is free: the material under the load slides along it, and the load carries
  /// no reaction in it (a loading head that pushes but lets the wood slide). At least one is
  /// true; a force load has all three.
  Components components = k_all_components;
  /// True if the load prescribes world component i (0 = x, 1 = y, 2 = z).
  bool prescribes(int i) const { return components[std::size_t(i)]; }
  /// Fraction of value applied at time t: min(t / ramp_s, 1), or 1 without a ramp.
  double ramp_factor(double t) const { return ramp_s > 0 ? std::min(t / ramp_s, 1.0) : 1.0; }
};

/// A rigid ground: the half-space normal . x >= offset_m that the body may not enter.
struct Ground {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit outward normal
  double offset_m = 0;                                ///< [m]
};

/// PBD numerics as written in the scene; unset fields are chosen by the preset (pbdwood resolves).
struct PbdSection {
  std::optional<std::string> preset;  ///< "interactive" or "reference"
  std::optional<double> spacing_m;
  std::optional<double> dt_s;
  std::optional<int> substeps;
  std::optional<int> iterations;
  /// [1/s] mass-proportional damping rate c >= 0: free velocities decay as exp(-c t), whatever
  /// dt_s and substeps are.
  std::optional<double> damping_per_s;
  std::optional<double> jitter;  ///< lattice jitter as a fraction of spacing, [0, 0.5)
  /// Seed of the random numbers of the sampling (lattice jitter, mesh filling), >= 0.
  std::optional<int> seed;
  /// [-] a run is at rest when kinetic energy <= rest_tolerance * elastic energy + 1e-30 J.
  std::optional<double> rest_tolerance;
  std::optional<std::string> solver;  ///< "global" (Newton-CG per step) or "gauss-seidel"
  std::optional<std::string> mode;    ///< "dynamic" (time steps) or "static" (load steps)
  std::optional<double> tolerance;    ///< global solver: relative residual of a converged step
  /// pbdwood writes the Voronoi fracture mesh (prep: voronoi.vtu; run: one .vtu per frame).
  std::optional<bool> voronoi_mesh;
  /// pbdwood's groups soften and cut where the failure criterion fails (solver/fracture.hpp).
  std::optional<bool> fracture;
};

/// When a test has ended: the specimen has failed once the reaction of `load` has fallen to
/// `force_below_peak` of its peak, as a testing machine stops after the load drops.
struct EndOfTest {
  std::string load;           ///< name of a displacement load
  double force_below_peak{};  ///< in (0, 1); required in the scene, no default
};

/// FE numerics as written in the scene; fem_reference resolves defaults.
struct FemSection {
  std::optional<int> degree;
  std::optional<double> cells_per_m;
  std::optional<int> load_steps;
  /// Duvaut-Lions viscosity of the damage model [s of the scene's time axis]; 0 = rate independent.
  std::optional<double> viscosity_s;
  /// Newton tangent of the damage model: "secant" or "consistent"; fem_reference resolves it.
  std::optional<std::string> tangent;
  /// Time integration of the damage model: "implicit" (backward Euler) or "impl-ex" (Oliver et
  /// al. 2008: extrapolated damage in the stress, implicit update of the history).
  std::optional<std::string> damage_integration;
  /// IMPL-EX: the largest damage increment of any point in one load step, in (0, 1]; steps that
  /// exceed it are shortened (fem_reference resolves the default).
  std::optional<double> damage_step;
  /// fem_reference's linear solver: "amg" (assembled matrix, CG + AMG) or "matrix_free"
  /// (matrix-free operator, CG + polynomial multigrid; elastic runs only).
  std::optional<std::string> linear_solver;
  /// fem_reference's continuum damage model on (true) or off (false: linear elasticity); unset =
  /// on when the material has every strength and fracture energy (always, for scene files).
  std::optional<bool> damage;
  /// Boxes whose cells fem_reference keeps linear elastic (no damage): bearing zones under loads
  /// and supports, standing in for the steel plates of a test rig. A cell belongs to a box if its
  /// centre lies in it. pbdwood ignores them.
  std::vector<Box> elastic_regions;
  /// fem_reference ends the run there, a success (exit 0); unset = at the end of the load path.
  std::optional<EndOfTest> end_of_test;
};

struct Scene {
  std::filesystem::path file;  ///< where it was read from (for messages and summaries)
  std::string name;
  Geometry geometry;
  FiberField fibers;
  Material material;
  std::vector<Support> supports;
  std::vector<Load> loads;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< [m/s^2]
  std::optional<Ground> ground;                       ///< contact half-space, if any
  double end_time_s = 0;
  std::optional<PbdSection> pbd;
  std::optional<FemSection> fem;
};

/// Reads and validates a scene file. Throws SceneError naming the file and the key.
Scene load_scene(const std::filesystem::path& file);
/// Same, from text already in memory; `file` is used in messages only.
Scene parse_scene(const std::string& text, const std::filesystem::path& file);

}  // namespace wood
