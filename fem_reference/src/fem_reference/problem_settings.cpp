#include "fem_reference/problem_settings.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace fem_reference {

ProblemSettings settings_from_scene(const wood::Scene& scene) {
  const std::string where = scene.file.string() + ": ";
  if (scene.ground)
    throw wood::SceneError(where +
                           "ground: fem_reference does not model contact; remove the ground");

  ProblemSettings s;
  const wood::FemSection fem = scene.fem.value_or(wood::FemSection{});
  if (fem.degree) {
    if (*fem.degree < 1 || *fem.degree > 4)
      throw wood::SceneError(where + "fem.degree: must be 1..4, got " +
                             std::to_string(*fem.degree));
    s.degree = static_cast<unsigned int>(*fem.degree);
  }
  if (fem.load_steps) {
    if (*fem.load_steps < 1)
      throw wood::SceneError(where + "fem.load_steps: must be >= 1, got " +
                             std::to_string(*fem.load_steps));
    s.load_steps = static_cast<unsigned int>(*fem.load_steps);
  }
  s.viscosity_s = fem.viscosity_s.value_or(0.0);
  if (fem.tangent == "consistent") {
    s.consistent_tangent = true;
    s.linear.preconditioner = "mumps";
  }
  s.implex = fem.damage_integration.value_or("implicit") == "impl-ex";
  if (fem.damage_step) {
    if (!s.implex)
      throw wood::SceneError(where +
                             "fem.damage_step: bounds the IMPL-EX damage lag; it needs "
                             "\"damage_integration\": \"impl-ex\"");
    s.implex_damage_step = *fem.damage_step;
  }
  s.end_of_test = fem.end_of_test;
  s.damage = fem.damage;
  s.elastic_regions = fem.elastic_regions;
  s.linear.method = fem.linear_solver.value_or("amg");
  // The matrix-free operator is instantiated for degrees 1 and 2 (elasticity_operator.cpp).
  // Whether the run is elastic is decided with the material (orthotropic_problem.cpp).
  if (s.linear.method == "matrix_free" && s.degree > 2)
    throw wood::SceneError(where + "fem.degree: the \"matrix_free\" linear solver is built for " +
                           "degrees 1 and 2, got " + std::to_string(s.degree));

  if (scene.geometry.type == wood::Geometry::Type::skeleton) {
    // The generated mesh is tetrahedral: the settings tetrahedra do not take are refused before
    // it is made (the same rules as for a tetrahedral mesh file, orthotropic_problem.cpp).
    if (s.linear.method == "matrix_free")
      throw wood::SceneError(where +
                             "fem.linear_solver: \"matrix_free\" takes hexahedral meshes only, "
                             "and a skeleton is meshed with tetrahedra; use \"amg\"");
    if (s.degree > 2)
      throw wood::SceneError(where +
                             "fem.degree: a skeleton is meshed with tetrahedra, which take "
                             "degrees 1 to 2");
    double least_radius = std::numeric_limits<double>::infinity();
    for (const auto& seg : scene.geometry.skeleton)
      least_radius = std::min({least_radius, seg.radius_from, seg.radius_to});
    const double cells_per_m = fem.cells_per_m.value_or(k_skeleton_cells_per_radius / least_radius);
    if (!(cells_per_m > 0) || !std::isfinite(cells_per_m))
      throw wood::SceneError(where + "fem.cells_per_m: must be positive");
    // A tetrahedron has about edge^3 / (6 sqrt 2) of volume; the solid lies within the
    // segments' bounding cylinders.
    double volume = 0;
    for (const auto& seg : scene.geometry.skeleton)
      volume += std::numbers::pi * std::pow(std::max(seg.radius_from, seg.radius_to), 2) *
                ((seg.to - seg.from).norm() + 2 * std::max(seg.radius_from, seg.radius_to));
    if (volume * std::pow(cells_per_m, 3) * 6 * std::sqrt(2.0) > 2e7)
      throw wood::SceneError(where + "fem.cells_per_m: mesh too large (over 2e7 tetrahedra)");
    s.skeleton_edge_m = 1 / cells_per_m;
    return s;
  }
  if (scene.geometry.type == wood::Geometry::Type::mesh) {
    // The resolution is the .msh file's; a cell density would be silently ignored.
    if (fem.cells_per_m)
      throw wood::SceneError(where +
                             "fem.cells_per_m: not used with geometry.type \"mesh\" (the mesh "
                             "file sets the resolution); remove it");
    return s;
  }
  const Eigen::Vector3d size = scene.geometry.size;
  if ((size.array() <= 0).any()) throw wood::SceneError(where + "geometry.size: must be positive");
  const double cells_per_m = fem.cells_per_m.value_or(4.0 / size.minCoeff());
  if (!(cells_per_m > 0) || !std::isfinite(cells_per_m))
    throw wood::SceneError(where + "fem.cells_per_m: must be positive");
  for (int d = 0; d < 3; ++d) {
    const double n = std::round(size[d] * cells_per_m);
    if (n > 1e6) throw wood::SceneError(where + "fem.cells_per_m: mesh too large");
    s.cells[static_cast<std::size_t>(d)] = static_cast<unsigned int>(std::max(1.0, n));
  }
  return s;
}

}  // namespace fem_reference
