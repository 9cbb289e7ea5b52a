#include "pbdwood/prep/scene_handles.hpp"

#include <string>
#include <vector>

namespace pbdwood {

namespace {
std::string region_key(const char* list, std::size_t i, const char* field) {
  return std::string(list) + "[" + std::to_string(i) + "]." + field;
}
}  // namespace

Model scene_model_base(const wood::Scene& scene) {
  Model model;
  model.material = scene.material;
  model.gravity = scene.gravity;
  if (scene.ground) {
    model.ground.enabled = true;
    model.ground.normal = scene.ground->normal;
    model.ground.offset = scene.ground->offset_m;
  }
  return model;
}

void add_scene_handles(Model& model, const wood::Scene& scene, double spacing_m,
                       const GroupSelector& by_group) {
  const std::string file = scene.file.string();
  Particles& p = model.particles;
  auto select = [&](const wood::Box& b, const std::string& group, const char* list,
                    std::size_t index) {
    std::vector<int> sel;
    if (!group.empty()) {
      const std::string key = region_key(list, index, "physical_group");
      if (!by_group)
        throw wood::SceneError(file + ": " + key +
                               ": pbdwood selects regions by physical group only on a sampled "
                               "surface that has them (a .msh file); use a box");
      sel = by_group(group, file + ": " + key);
    } else {
      for (int i = 0; i < p.size(); ++i)
        if (b.contains(p.rest_x.col(i))) sel.push_back(i);
    }
    if (sel.empty())
      throw wood::SceneError(
          file + ": " + region_key(list, index, group.empty() ? "box" : "physical_group") +
          ": the region selects no particle at spacing " + std::to_string(spacing_m) + " m");
    return sel;
  };
  for (std::size_t s = 0; s < scene.supports.size(); ++s) {
    const wood::Support& support = scene.supports[s];
    Handle hd;
    hd.name = support.name;
    hd.kind =
        support.type == wood::Support::Type::roller ? Handle::Kind::roller : Handle::Kind::clamp;
    hd.normal = support.normal;  // unit, checked by the scene reader
    hd.particles = select(support.box, support.physical_group, "supports", s);
    model.handles.push_back(hd);
  }
  for (std::size_t l = 0; l < scene.loads.size(); ++l) {
    const wood::Load& load = scene.loads[l];
    Handle hd;
    hd.name = load.name;
    hd.kind =
        load.type == wood::Load::Type::force ? Handle::Kind::force : Handle::Kind::displacement;
    hd.particles = select(load.box, load.physical_group, "loads", l);
    hd.value = load.value;
    hd.components = load.components;
    hd.ramp_s = load.ramp_s;
    model.handles.push_back(hd);
  }
  for (const Handle& hd : model.handles)
    if (hd.kinematic())
      for (int i : hd.particles) p.inv_mass[i] = p.inv_inertia[i] = 0.0;
}

}  // namespace pbdwood
