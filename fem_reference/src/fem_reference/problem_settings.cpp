#include "fem_reference/problem_settings.hpp"

#include <cmath>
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

  if (scene.geometry.type == wood::Geometry::Type::skeleton)
    throw wood::SceneError(where +
                           "geometry.type: fem_reference does not mesh a skeleton; give it a "
                           "volume mesh of the same shape (geometry.type \"mesh\")");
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
