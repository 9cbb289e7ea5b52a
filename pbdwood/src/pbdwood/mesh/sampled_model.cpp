#include "pbdwood/mesh/sampled_model.hpp"

#include <algorithm>
#include <cmath>

#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/gmsh_surface.hpp"
#include "pbdwood/mesh/point_grid.hpp"
#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"
#include "pbdwood/model/shape_matching_groups.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/prep/model_assembly.hpp"
#include "pbdwood/prep/scene_handles.hpp"

namespace pbdwood {

SurfaceMesh scene_surface(const wood::Scene& scene) {
  const std::string file = scene.file.string();
  if (scene.geometry.type == wood::Geometry::Type::box)
    return box_without(scene.geometry.size, scene.geometry.cutouts);
  if (scene.geometry.type == wood::Geometry::Type::skeleton) {
    const std::string where = file + ": geometry.segments";
    // The free ends and the bark are named only where a region needs them.
    const bool named = std::any_of(scene.supports.begin(), scene.supports.end(),
                                   [](const auto& s) { return !s.physical_group.empty(); }) ||
                       std::any_of(scene.loads.begin(), scene.loads.end(),
                                   [](const auto& l) { return !l.physical_group.empty(); });
    const GmshTriangles t =
        skeleton_triangles(scene.geometry.skeleton, scene.geometry.mesh_size_m, where, named);
    SurfaceMesh surface{t.vertices, t.triangles, t.groups};
    orient_outward(surface);
    check_closed_surface(surface, where);
    return surface;
  }
  const std::string where = file + ": geometry.file: " + scene.geometry.mesh_file.string();
  SurfaceMesh surface =
      read_surface_mesh(scene.geometry.mesh_file, scene.geometry.scale, file + ": geometry.file");
  check_closed_surface(surface, where);
  return surface;
}

namespace {

/// Each particle's fibre frame, world from fibre, as a quaternion.
std::vector<Eigen::Quaterniond> fibre_frames(const wood::FiberField& fibres,
                                             const Eigen::Matrix3Xd& x, const std::string& file) {
  std::vector<Eigen::Quaterniond> q(x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    try {
      q[i] = Eigen::Quaterniond(fibres.frame_at(x.col(i))).normalized();
    } catch (const std::domain_error& e) {
      throw wood::SceneError(file + ": fibers: " + e.what());
    }
  }
  return q;
}

/// The particles whose Voronoi cells the triangles `faces` of the surface touch: the nearest
/// particle to each of a set of points spread over every triangle (the centroids of its
/// subdivision into n^2 similar triangles, n such that their edges are under a quarter spacing).
/// What fem_reference takes for a physical surface, the nodes of its faces, is here the particles
/// the faces bound. Every point of the solid lies within FibreSamplingRule::reach spacings of a
/// particle, so the search radius always finds one.
std::vector<int> particles_on_faces(const SurfaceMesh& surface, const std::vector<int>& faces,
                                    const Eigen::Matrix3Xd& x, double h) {
  PointGrid grid(x.rowwise().minCoeff(), x.rowwise().maxCoeff(), h);
  for (Eigen::Index i = 0; i < x.cols(); ++i) grid.add(static_cast<int>(i), x.col(i));
  const double radius = FibreSamplingRule::reach * h;
  std::vector<char> chosen(x.cols(), 0);
  auto nearest = [&](const Eigen::Vector3d& q) {
    int best = -1;
    double best_d2 = radius * radius;
    grid.for_each_near(q, radius, [&](int i) {
      const double d2 = (x.col(i) - q).squaredNorm();
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = i;
      }
    });
    if (best >= 0) chosen[best] = 1;
  };
  for (int f : faces) {
    const Eigen::Vector3d a = surface.vertices.col(surface.triangles(0, f));
    const Eigen::Vector3d b = surface.vertices.col(surface.triangles(1, f));
    const Eigen::Vector3d c = surface.vertices.col(surface.triangles(2, f));
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / (0.25 * h))));
    const auto at = [&](double u, double v) { return a + (u / n) * (b - a) + (v / n) * (c - a); };
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        nearest(at(i + 1.0 / 3, j + 1.0 / 3));
        if (i + j + 1 < n) nearest(at(i + 2.0 / 3, j + 2.0 / 3));
      }
  }
  std::vector<int> out;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if (chosen[i]) out.push_back(static_cast<int>(i));
  return out;
}

}  // namespace

bool needs_sampling(const wood::Scene& scene) {
  return scene.geometry.type != wood::Geometry::Type::box ||
         scene.fibers.type != wood::FiberField::Type::uniform;
}

Model build_scene_model(const wood::Scene& scene, const Numerics& numerics,
                        SamplingStatistics* statistics, SurfaceMesh* surface) {
  if (!needs_sampling(scene)) {
    Model model = build_lattice_model(scene, numerics);
    if (surface) *surface = scene_surface(scene);
    return model;
  }
  SurfaceMesh sampled = scene_surface(scene);
  Model model = build_sampled_model(scene, sampled, numerics, statistics);
  if (surface) *surface = std::move(sampled);
  return model;
}

Model build_sampled_model(const wood::Scene& scene, const Numerics& numerics,
                          SamplingStatistics* statistics) {
  return build_sampled_model(scene, scene_surface(scene), numerics, statistics);
}

Model build_sampled_model(const wood::Scene& scene, const SurfaceMesh& surface,
                          const Numerics& numerics, SamplingStatistics* statistics) {
  const std::string file = scene.file.string();
  if (scene.geometry.type == wood::Geometry::Type::box && !scene.geometry.cutouts.empty())
    throw wood::SceneError(file +
                           ": geometry.cutouts: pbdwood fills a box with cutouts only on the "
                           "lattice, which needs uniform grain; give the notched shape as a "
                           "mesh instead");
  const SolidRegion solid(surface);
  const double h = numerics.spacing_m;
  const FibreSampling sampling = sample_fibres(solid, scene.fibers, h, numerics.seed);
  const int n = static_cast<int>(sampling.positions.cols());
  if (n < 2)
    throw wood::SceneError(file + ": pbd.spacing_m: " + std::to_string(h) +
                           " m leaves fewer than two particles in the solid");
  const VoronoiCells cells =
      voronoi_cells(sampling.positions, solid, kMaxGroupMembers - 1, FibreSamplingRule::reach * h);

  Model model = scene_model_base(scene);
  SampledTopology topology;
  topology.fibre_frame = fibre_frames(scene.fibers, sampling.positions, file);
  model.fibre_frame = topology.fibre_frame[0];
  // The mean cell: one spacing along the rods, the rest of the mean volume across them.
  const double mean_volume = solid.volume() / n;
  const double across = std::sqrt(mean_volume / h);
  model.cell_size = Eigen::Vector3d(h, across, across);

  Particles& p = model.particles;
  p.resize(n);
  const double rho = scene.material.density;
  for (int i = 0; i < n; ++i) {
    const double volume = cells.volume[i];
    const double mass = rho * volume;
    const double radius = 0.5 * std::cbrt(volume);
    p.rest_x.col(i) = p.x.col(i) = p.x_prev.col(i) = sampling.positions.col(i);
    p.mass[i] = mass;
    p.inv_mass[i] = 1.0 / mass;
    p.radius[i] = radius;
    p.inv_inertia[i] = 1.0 / (0.4 * mass * radius * radius);  // solid sphere, 2/5 m r^2
  }
  add_scene_handles(model, scene, h, [&](const std::string& group, const std::string& key) {
    const auto it = surface.face_groups.find(group);
    if (it == surface.face_groups.end()) {
      std::string names;
      for (const auto& [name, faces] : surface.face_groups)
        names += (names.empty() ? "" : ", ") + name;
      throw wood::SceneError(key + ": the surface has no physical surface \"" + group + "\" (" +
                             (names.empty() ? "it has none" : "it has: " + names) + ")");
    }
    return particles_on_faces(surface, it->second, p.rest_x, h);
  });
  topology.members.resize(n);
  for (int i = 0; i < n; ++i) {
    topology.members[i].push_back(i);
    topology.members[i].insert(topology.members[i].end(), cells.neighbours[i].begin(),
                               cells.neighbours[i].end());
  }
  finish_model(model, topology, sampling.rods);

  if (statistics) {
    SamplingStatistics& s = *statistics;
    s = SamplingStatistics{};
    s.particles = n;
    int on_rods = 0;
    for (const auto& r : sampling.rods) {
      if (r.size() < 2) {
        ++s.unrodded;
        continue;
      }
      ++s.rods;
      on_rods += static_cast<int>(r.size());
      for (std::size_t k = 0; k + 1 < r.size(); ++k) {
        const Eigen::Vector3d a = p.rest_x.col(r[k]), b = p.rest_x.col(r[k + 1]);
        const Eigen::Vector3d L = scene.fibers.frame_at(0.5 * (a + b)).col(0);
        const double angle = std::acos(std::min(1.0, std::abs((b - a).normalized().dot(L))));
        s.mean_edge_angle_rad += angle;
        s.max_edge_angle_rad = std::max(s.max_edge_angle_rad, angle);
      }
    }
    const int edges = on_rods - s.rods;
    if (edges > 0) s.mean_edge_angle_rad /= edges;
    s.mean_rod_particles = s.rods ? static_cast<double>(on_rods) / s.rods : 0.0;
    s.group_min = kMaxGroupMembers;
    for (const auto& m : topology.members) {
      const int size = static_cast<int>(m.size());
      s.group_min = std::min(s.group_min, size);
      s.group_max = std::max(s.group_max, size);
      s.group_mean += size;
    }
    s.group_mean /= n;
    s.clipped_cells = cells.clipped;
    s.solid_volume_m3 = solid.volume();
    for (double v : cells.volume) s.cell_volume_m3 += v;
  }
  return model;
}

}  // namespace pbdwood
