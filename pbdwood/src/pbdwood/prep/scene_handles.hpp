#pragma once
// What every builder takes from a scene besides the geometry: the material, gravity and ground,
// and the handles of its supports and loads on a placed set of particles: a particle belongs to
// a region when its rest position lies in the region's box, or as the builder selects it for a
// physical group of the surface. Kinematic handles (clamps, rollers,
// displacements) get zero inverse mass and inertia.
#include <functional>
#include <string>
#include <vector>

#include "pbdwood/model/model.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// A model without particles that holds the scene's material, gravity and ground.
Model scene_model_base(const wood::Scene& scene);

/// The particles of a region named by a physical group: `group` the name, `key` the scene key
/// ("supports[0].physical_group") for messages. Given by builders that know the surface's groups.
using GroupSelector =
    std::function<std::vector<int>(const std::string& group, const std::string& key)>;

/// Throws wood::SceneError "<file>: supports[i].box: the region selects no particle at spacing
/// <spacing_m> m" for an empty region, and "<file>: supports[i].physical_group: ..." for a region
/// by physical group where `by_group` is empty (a lattice has no surface groups).
void add_scene_handles(Model& model, const wood::Scene& scene, double spacing_m,
                       const GroupSelector& by_group = {});

}  // namespace pbdwood
