#pragma once
// One material point of the damage model (10 mm crack band widths), for tests of the constitutive
// update alone, without a mesh; and the constraints of a one-element bar in uniaxial stress.
#include <Eigen/Core>

#include "fem_reference/constitutive.hpp"
#include "fem_reference/verification_hooks.hpp"
#include "fem_reference/voigt.hpp"
#include "wood/material.hpp"

namespace fem_test {

struct MaterialPoint {
  fem_reference::DamageModel model;
  fem_reference::PointHistory committed;
};

/// The damage model of material `m` (as fem_reference::damage_model sets it from a scene) and an
/// unloaded point with the grain frame `frame` (columns L, R, T in world components).
inline MaterialPoint material_point(const wood::Material& m, const Eigen::Matrix3d& frame) {
  using namespace fem_reference;
  MaterialPoint p;
  p.model.damage = true;
  p.model.strength = m.strength;
  p.model.energy = m.fracture;
  p.model.S0 = m.elastic.compliance();
  p.model.C0 = m.elastic.stiffness();
  p.model.E_L = m.elastic.E_L;
  p.model.E_R = m.elastic.E_R;
  p.model.E_T = m.elastic.E_T;
  p.model.compression = compression_laws(m);
  p.committed.Q = frame_to_tensor(frame);
  p.committed.C_world = rotate_to_world(stiffness_from_voigt(p.model.C0), p.committed.Q);
  p.committed.width = {{0.01, 0.01, 0.01}};
  return p;
}

/// One cell [0, a] x [0, b] x [0, c] stretched along x by u in uniaxial stress: the corners of
/// x = 0 held and those of x = a moved by u along x, the rigid-body motions across x removed at
/// three corners, every other displacement free.
inline void constrain_uniaxial_bar(fem_reference::VerificationHooks& hooks,
                                   const Eigen::Vector3d& edges, double u) {
  const double a = edges.x(), b = edges.y(), c = edges.z();
  for (const double y : {0.0, b})
    for (const double z : {0.0, c}) {
      hooks.point_constraints.push_back({{0, y, z}, 0, 0});
      hooks.point_constraints.push_back({{a, y, z}, 0, u});
    }
  const Eigen::Vector3d O(0, 0, 0), B(a, 0, 0), C(0, b, 0);
  hooks.point_constraints.push_back({O, 1, 0});
  hooks.point_constraints.push_back({O, 2, 0});
  hooks.point_constraints.push_back({B, 1, 0});
  hooks.point_constraints.push_back({B, 2, 0});
  hooks.point_constraints.push_back({C, 2, 0});
}

}  // namespace fem_test
