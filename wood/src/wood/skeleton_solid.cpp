#include "wood/skeleton_solid.hpp"

#include <gmsh.h>
#include <omp.h>

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <utility>

#include "wood/scene.hpp"

namespace wood {

GmshSession::GmshSession() : m_omp_threads(omp_get_max_threads()) {
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
}

GmshSession::~GmshSession() {
  gmsh::finalize();
  // gmsh applies its option General.NumThreads (default 1) through omp_set_num_threads, for the
  // whole process: give the process back the thread count it had.
  omp_set_num_threads(m_omp_threads);
}

namespace {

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

/// A point where segment ends meet: its position, the largest radius there and how many ends.
struct Joint {
  Eigen::Vector3d x;
  double radius;
  int ends;
};

/// The segments' end points, merged where they coincide to 1e-9 of the segment's length.
/// end_joint[2 i] is the joint of segment i's `from`, end_joint[2 i + 1] that of its `to`.
std::vector<Joint> joints_of(const std::vector<SkeletonSegment>& segments,
                             std::vector<std::size_t>& end_joint) {
  std::vector<Joint> joints;
  end_joint.clear();
  for (const SkeletonSegment& s : segments)
    for (const auto& [x, r] : {std::pair{s.from, s.radius_from}, std::pair{s.to, s.radius_to}}) {
      const double tol = 1e-9 * (s.to - s.from).norm();
      auto it = std::find_if(joints.begin(), joints.end(),
                             [&](const Joint& j) { return (j.x - x).norm() <= tol; });
      if (it == joints.end()) {
        end_joint.push_back(joints.size());
        joints.push_back({x, r, 1});
      } else {
        end_joint.push_back(static_cast<std::size_t>(it - joints.begin()));
        it->radius = std::max(it->radius, r);
        ++it->ends;
      }
    }
  return joints;
}

}  // namespace

int skeleton_solid_count(const std::vector<SkeletonSegment>& segments) {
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

void add_skeleton_solid(const std::vector<SkeletonSegment>& segments, const std::string& where) {
  if (const int solids = skeleton_solid_count(segments); solids != 1)
    throw SceneError(where + ": the segments make " + std::to_string(solids) +
                     " separate solids; every segment must touch another");
  namespace occ = gmsh::model::occ;
  gmsh::vectorpair parts;
  // OpenCASCADE reports failed booleans by throwing; they are the skeleton's fault.
  try {
    for (const SkeletonSegment& s : segments) {
      const Eigen::Vector3d d = s.to - s.from;
      // OpenCASCADE's cone needs two different radii (BRepPrimAPI_MakeCone refuses a zero
      // half-angle); equal radii are a cylinder.
      parts.push_back({3, s.radius_from == s.radius_to
                              ? occ::addCylinder(s.from.x(), s.from.y(), s.from.z(), d.x(), d.y(),
                                                 d.z(), s.radius_from)
                              : occ::addCone(s.from.x(), s.from.y(), s.from.z(), d.x(), d.y(),
                                             d.z(), s.radius_from, s.radius_to)});
    }
    std::vector<std::size_t> end_joint;
    for (const Joint& j : joints_of(segments, end_joint))
      if (j.ends > 1) parts.push_back({3, occ::addSphere(j.x.x(), j.x.y(), j.x.z(), j.radius)});
    if (parts.size() > 1) {
      gmsh::vectorpair fused;
      std::vector<gmsh::vectorpair> map;
      occ::fuse({parts[0]}, gmsh::vectorpair(parts.begin() + 1, parts.end()), fused, map);
      if (fused.size() != 1)
        throw SceneError(where + ": the segments make " + std::to_string(fused.size()) +
                         " separate solids; every segment must touch another");
    }
    occ::synchronize();
  } catch (const SceneError&) {
    throw;
  } catch (...) {
    throw SceneError(where + ": gmsh's OpenCASCADE booleans failed on the segments");
  }
}

std::vector<std::string> add_skeleton_physical_groups(const std::vector<SkeletonSegment>& segments,
                                                      const std::string& where) {
  std::vector<std::string> end_groups;
  gmsh::vectorpair volumes, surfaces;
  gmsh::model::getEntities(volumes, 3);
  gmsh::model::getEntities(surfaces, 2);
  // Physical tags: the volume 1; the surfaces 1, 2, ... in the order ends first, bark last
  // (deal.II's GridIn turns them into the cells' material_id and the faces' boundary_id).
  gmsh::model::setPhysicalName(3, gmsh::model::addPhysicalGroup(3, {volumes.front().second}),
                               "wood");
  std::vector<int> bark;
  for (const auto& [dim, tag] : surfaces) bark.push_back(tag);
  std::vector<std::size_t> end_joint;
  const std::vector<Joint> joints = joints_of(segments, end_joint);
  for (std::size_t i = 0; i < segments.size(); ++i)
    for (int end = 0; end < 2; ++end) {
      if (joints[end_joint[2 * i + static_cast<std::size_t>(end)]].ends > 1) continue;
      const SkeletonSegment& s = segments[i];
      const Eigen::Vector3d x = end == 0 ? s.from : s.to;
      const double r = end == 0 ? s.radius_from : s.radius_to;
      const std::string name = "seg" + std::to_string(i) + (end == 0 ? "_from" : "_to");
      // The flat end is the plane face whose centroid is the end point: a whole disc of radius r
      // has its centroid there exactly; 1e-6 r allows for OpenCASCADE's integration.
      std::optional<int> face;
      for (const int tag : bark) {
        std::string type;
        gmsh::model::getType(2, tag, type);
        if (type != "Plane") continue;
        double cx = 0, cy = 0, cz = 0;
        gmsh::model::occ::getCenterOfMass(2, tag, cx, cy, cz);
        if ((Eigen::Vector3d(cx, cy, cz) - x).norm() <= 1e-6 * r) face = tag;
      }
      if (!face)
        throw SceneError(where + "[" + std::to_string(i) + "]: its free end " +
                         (end == 0 ? "\"from\"" : "\"to\"") +
                         " is not a whole flat disc of the solid (another segment cuts it); "
                         "move the segments apart or join the ends");
      bark.erase(std::find(bark.begin(), bark.end(), *face));
      gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, {*face}), name);
      end_groups.push_back(name);
    }
  gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, bark), "bark");
  return end_groups;
}

SkeletonVolumeMesh write_skeleton_volume_mesh(const std::vector<SkeletonSegment>& segments,
                                              double edge, const std::filesystem::path& msh,
                                              const std::string& where) {
  GmshSession session;
  gmsh::model::add("skeleton");
  add_skeleton_solid(segments, where);
  SkeletonVolumeMesh result;
  result.end_groups = add_skeleton_physical_groups(segments, where);
  try {
    gmsh::option::setNumber("Mesh.MeshSizeMax", edge);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * edge);
    gmsh::option::setNumber("Mesh.ElementOrder", 1);
    // One thread: gmsh's parallel meshers do not give the same mesh from run to run.
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::option::setNumber("Mesh.MaxNumThreads3D", 1);
    gmsh::model::mesh::generate(3);
  } catch (...) {
    throw SceneError(where + ": gmsh could not mesh the skeleton's volume");
  }
  std::vector<std::size_t> tets, tet_nodes;
  gmsh::model::mesh::getElementsByType(4, tets, tet_nodes);
  if (tets.empty()) throw SceneError(where + ": gmsh made no tetrahedra of the skeleton");
  result.tetrahedra = tets.size();
  std::sort(tet_nodes.begin(), tet_nodes.end());
  result.nodes =
      static_cast<std::size_t>(std::unique(tet_nodes.begin(), tet_nodes.end()) - tet_nodes.begin());
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::option::setNumber("Mesh.Binary", 0);
  gmsh::option::setNumber("Mesh.SaveAll", 0);
  try {
    gmsh::write(msh.string());
  } catch (...) {
    throw std::runtime_error("cannot write " + msh.string());
  }
  return result;
}

}  // namespace wood
