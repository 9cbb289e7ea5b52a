#include "pbdwood/mesh/gmsh_surface.hpp"

#include <gmsh.h>

#include <unordered_map>
#include <vector>

#include "wood/scene.hpp"
#include "wood/skeleton_solid.hpp"

namespace pbdwood {

using wood::GmshSession;

namespace {

/// The type-2 triangles of the current model and the nodes they use.
GmshTriangles current_triangles(const std::string& where) {
  std::vector<std::size_t> element_tags, node_tags_of_elements, node_tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getElementsByType(2, element_tags, node_tags_of_elements);
  gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, true, false);
  if (element_tags.empty()) throw wood::SceneError(where + ": holds no triangles (gmsh type 2)");
  std::unordered_map<std::size_t, int> index_of_tag;
  std::vector<std::size_t> used;
  for (std::size_t tag : node_tags_of_elements)
    if (index_of_tag.emplace(tag, static_cast<int>(used.size())).second) used.push_back(tag);
  std::unordered_map<std::size_t, std::size_t> position_of_tag;
  for (std::size_t i = 0; i < node_tags.size(); ++i) position_of_tag.emplace(node_tags[i], i);
  GmshTriangles t;
  t.vertices.resize(3, static_cast<Eigen::Index>(used.size()));
  for (std::size_t i = 0; i < used.size(); ++i) {
    const auto it = position_of_tag.find(used[i]);
    if (it == position_of_tag.end())
      throw wood::SceneError(where + ": a triangle names node " + std::to_string(used[i]) +
                             ", which the file does not define");
    for (int a = 0; a < 3; ++a)
      t.vertices(a, static_cast<Eigen::Index>(i)) = coords[3 * it->second + a];
  }
  t.triangles.resize(3, static_cast<Eigen::Index>(element_tags.size()));
  for (std::size_t f = 0; f < element_tags.size(); ++f)
    for (int k = 0; k < 3; ++k)
      t.triangles(k, static_cast<Eigen::Index>(f)) =
          index_of_tag.at(node_tags_of_elements[3 * f + k]);
  // Named physical surfaces: the triangles of each of their entities.
  std::unordered_map<std::size_t, int> triangle_of_tag;
  for (std::size_t f = 0; f < element_tags.size(); ++f)
    triangle_of_tag.emplace(element_tags[f], static_cast<int>(f));
  gmsh::vectorpair physical;
  gmsh::model::getPhysicalGroups(physical, 2);
  for (const auto& [dim, tag] : physical) {
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    if (name.empty()) continue;
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    std::vector<int>& members = t.groups[name];
    for (int entity : entities) {
      std::vector<std::size_t> tags, nodes;
      gmsh::model::mesh::getElementsByType(2, tags, nodes, entity);
      for (std::size_t e : tags)
        if (const auto it = triangle_of_tag.find(e); it != triangle_of_tag.end())
          members.push_back(it->second);
    }
    std::sort(members.begin(), members.end());
    members.erase(std::unique(members.begin(), members.end()), members.end());
  }
  return t;
}

}  // namespace

GmshTriangles read_gmsh_triangles(const std::filesystem::path& file, const std::string& where) {
  GmshSession session;
  try {
    gmsh::open(file.string());
    return current_triangles(where);
  } catch (const wood::SceneError&) {
    throw;
  } catch (...) {
    throw wood::SceneError(where + ": gmsh cannot read it as a mesh");
  }
}

GmshTriangles skeleton_triangles(const std::vector<wood::SkeletonSegment>& segments,
                                 double mesh_size, const std::string& where, bool named_groups) {
  GmshSession session;
  gmsh::model::add("skeleton");
  wood::add_skeleton_solid(segments, where);
  if (named_groups) wood::add_skeleton_physical_groups(segments, where);
  try {
    gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * mesh_size);
    gmsh::model::mesh::generate(2);
    return current_triangles(where);
  } catch (const wood::SceneError&) {
    throw;
  } catch (...) {
    throw wood::SceneError(where + ": gmsh could not mesh the skeleton's surface");
  }
}

}  // namespace pbdwood
