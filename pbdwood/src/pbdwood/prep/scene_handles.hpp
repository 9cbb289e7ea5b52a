#pragma once
// What every builder takes from a scene besides the geometry: the material, gravity and ground,
// and the handles of its supports and loads on a placed set of particles: a particle belongs to
// a region when its rest position lies in the region's box. Kinematic handles (clamps, rollers,
// displacements) get zero inverse mass and inertia.
#include "pbdwood/model/model.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// A model without particles that holds the scene's material, gravity and ground.
Model scene_model_base(const wood::Scene& scene);

/// Throws wood::SceneError "<file>: supports[i].box: the region selects no particle at spacing
/// <spacing_m> m" for an empty region.
void add_scene_handles(Model& model, const wood::Scene& scene, double spacing_m);

}  // namespace pbdwood
