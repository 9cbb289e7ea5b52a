#pragma once
// Scenes built in code for the FE verification tests, so that they depend neither on preset
// tables nor on the JSON reader.
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "wood/beam_theory.hpp"
#include "wood/scene.hpp"

namespace fem_test {

/// Sitka spruce, clear wood at 12 % moisture: E_L = 10.8 GPa and the ratios of Wood Handbook
/// FPL-GTR-282 (2021), table 5-1: E_R/E_L 0.078, E_T/E_L 0.043, G_LR/E_L 0.064, G_LT/E_L 0.061,
/// G_RT/E_L 0.003, nu_LR 0.372, nu_LT 0.467, nu_RT 0.435.
inline wood::Material spruce() {
  wood::Material m;
  m.name = "test-spruce";
  m.density = 400;
  auto& e = m.elastic;
  e.E_L = 10.8e9;
  e.E_R = 0.078 * e.E_L;
  e.E_T = 0.043 * e.E_L;
  e.G_LR = 0.064 * e.E_L;
  e.G_LT = 0.061 * e.E_L;
  e.G_RT = 0.003 * e.E_L;
  e.nu_LR = 0.372;
  e.nu_LT = 0.467;
  e.nu_RT = 0.435;
  return m;
}

/// Uniform fibre frame from L and a vector in the L-R plane (orthonormalised, T = L x R).
inline wood::FiberField fibers(Eigen::Vector3d L, Eigen::Vector3d R_hint) {
  wood::FiberField f;
  f.L = L.normalized();
  f.R = (R_hint - R_hint.dot(f.L) * f.L).normalized();
  f.T = f.L.cross(f.R);
  return f;
}

inline wood::Box box(Eigen::Vector3d lo, Eigen::Vector3d hi) {
  wood::Box b;
  b.lo = lo;
  b.hi = hi;
  return b;
}

/// A box scene without supports or loads.
inline wood::Scene box_scene(const std::string& name, Eigen::Vector3d size) {
  wood::Scene s;
  s.name = name;
  s.file = name + " (built in code)";
  s.geometry.type = wood::Geometry::Type::box;
  s.geometry.size = size;
  s.material = spruce();
  return s;
}

inline wood::Load force(const std::string& name, wood::Box b, Eigen::Vector3d value) {
  wood::Load l;
  l.name = name;
  l.type = wood::Load::Type::force;
  l.box = b;
  l.value = value;
  return l;
}

inline wood::Support clamp(const std::string& name, wood::Box b) {
  wood::Support s;
  s.name = name;
  s.box = b;
  return s;
}

/// The example scene's cantilever (scenes/spruce-cantilever.json): 0.5 x 0.05 x 0.05 m, fibres
/// L = x, R = y, tip force -50 N in z. For comparison with beam theory the clamp and the load
/// select only the end faces (boxes thinner than any cell) rather than the scene's 1 cm slabs.
inline wood::Scene cantilever() {
  wood::Scene s = box_scene("cantilever", {0.5, 0.05, 0.05});
  s.fibers = fibers({1, 0, 0}, {0, 1, 0});
  const double eps = 1e-9;
  s.supports.push_back(clamp("root", box({-1, -1, -1}, {eps, 1, 1})));
  s.loads.push_back(force("tip", box({0.5 - eps, -1, -1}, {1, 1, 1}), {0, 0, -50}));
  return s;
}

/// The example scene's regions as written (scenes/spruce-cantilever.json), with the shared load
/// semantics: the clamp fixes every node with x <= 0.01, the force is a body force over the
/// material with x >= 0.49. A cantilever clamped at x = 0.01, loaded over [0.49, 0.5].
inline wood::Scene example_cantilever() {
  wood::Scene s = box_scene("example-cantilever", {0.5, 0.05, 0.05});
  s.fibers = fibers({1, 0, 0}, {0, 1, 0});
  s.supports.push_back(clamp("root", box({-1, -1, -1}, {0.01, 1, 1})));
  s.loads.push_back(force("tip", box({0.49, -1, -1}, {1, 1, 1}), {0, 0, -50}));
  return s;
}

/// Beam-theory answers for a box scene bent in the x-z plane (L = x, load along T = z, so
/// E = E_L and G = G_LT); the formulas are wood/beam_theory.hpp's.
inline wood::RectangularSection section(const wood::Scene& s) {
  return {s.geometry.size[1], s.geometry.size[2]};
}

/// Cantilever clamped at x = c, force F spread over the material in [a, b] (mean over [a, b]).
inline double timoshenko_distributed_load_deflection(const wood::Scene& s, double F, double c,
                                                     double a, double b) {
  const auto& e = s.material.elastic;
  return wood::timoshenko_distributed_load_deflection(F, c, a, b, e.E_L, e.G_LT, section(s));
}

/// Cantilever of the box's length under an end-face load F.
inline double timoshenko_tip_deflection(const wood::Scene& s, double F) {
  const auto& e = s.material.elastic;
  return wood::timoshenko_tip_deflection(F, s.geometry.size[0], e.E_L, e.G_LT, section(s));
}

}  // namespace fem_test
