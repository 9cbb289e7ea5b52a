#include "pbdwood/mesh/gmsh_surface.hpp"

#include <gmsh.h>

#include <algorithm>
#include <limits>
#include <unordered_map>
#include <vector>

#include "wood/scene.hpp"

namespace pbdwood {

namespace {
/// gmsh keeps one global model: initialise it for one read and finalise it on every exit path.
struct GmshSession {
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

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

/// Distance between the segments p1 + s d1 and p2 + t d2, s, t in [0, 1] (Ericson, Real-Time
/// Collision Detection, 2005, sec. 5.1.9: the closest points of the lines, clamped to the
/// segments in turn). Neither segment is degenerate (the scene reader refuses from == to).
double segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                        const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  double s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

/// The number of separate solids the cones make: two touch where their axes come within the
/// sum of their largest radii.
int solid_count(const std::vector<wood::SkeletonSegment>& segments) {
  const std::size_t n = segments.size();
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto& a = segments[i];
      const auto& b = segments[j];
      const double reach =
          std::max(a.radius_from, a.radius_to) + std::max(b.radius_from, b.radius_to);
      if (segment_distance(a.from, a.to, b.from, b.to) <= reach) parent[root(i)] = root(j);
    }
  int count = 0;
  for (std::size_t i = 0; i < n; ++i) count += root(i) == i;
  return count;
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
                                 double mesh_size, const std::string& where) {
  if (const int solids = solid_count(segments); solids != 1)
    throw wood::SceneError(where + ": the segments make " + std::to_string(solids) +
                           " separate solids; every segment must touch another");
  GmshSession session;
  gmsh::model::add("skeleton");
  namespace occ = gmsh::model::occ;
  gmsh::vectorpair parts;
  // OpenCASCADE reports failed booleans by throwing; they are the skeleton's fault.
  try {
    for (const wood::SkeletonSegment& s : segments) {
      const Eigen::Vector3d d = s.to - s.from;
      parts.push_back({3, occ::addCone(s.from.x(), s.from.y(), s.from.z(), d.x(), d.y(), d.z(),
                                       s.radius_from, s.radius_to)});
    }
    // Joints: points where two or more segment ends meet (to 1e-9 of the segment's length).
    struct Joint {
      Eigen::Vector3d x;
      double radius;
      int ends;
    };
    std::vector<Joint> joints;
    for (const wood::SkeletonSegment& s : segments)
      for (const auto& [x, r] : {std::pair{s.from, s.radius_from}, std::pair{s.to, s.radius_to}}) {
        const double tol = 1e-9 * (s.to - s.from).norm();
        auto it = std::find_if(joints.begin(), joints.end(),
                               [&](const Joint& j) { return (j.x - x).norm() <= tol; });
        if (it == joints.end())
          joints.push_back({x, r, 1});
        else {
          it->radius = std::max(it->radius, r);
          ++it->ends;
        }
      }
    for (const Joint& j : joints)
      if (j.ends > 1) parts.push_back({3, occ::addSphere(j.x.x(), j.x.y(), j.x.z(), j.radius)});
    if (parts.size() > 1) {
      gmsh::vectorpair fused;
      std::vector<gmsh::vectorpair> map;
      occ::fuse({parts[0]}, gmsh::vectorpair(parts.begin() + 1, parts.end()), fused, map);
      if (fused.size() != 1)
        throw wood::SceneError(where + ": the segments make " + std::to_string(fused.size()) +
                               " separate solids; every segment must touch another");
    }
  } catch (const wood::SceneError&) {
    throw;
  } catch (...) {
    throw wood::SceneError(where + ": gmsh's OpenCASCADE booleans failed on the segments");
  }
  try {
    occ::synchronize();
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
