#include "pbdwood/mesh/sampled_model.hpp"

#include <algorithm>
#include <cmath>

#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/gmsh_surface.hpp"
#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"
#include "pbdwood/model/shape_matching_groups.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/prep/model_assembly.hpp"
#include "pbdwood/prep/scene_handles.hpp"

namespace pbdwood {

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

}  // namespace

SurfaceMesh scene_surface(const wood::Scene& scene) {
  const std::string file = scene.file.string();
  if (scene.geometry.type == wood::Geometry::Type::box)
    return box_without(scene.geometry.size, scene.geometry.cutouts);
  if (scene.geometry.type == wood::Geometry::Type::skeleton) {
    const std::string where = file + ": geometry.segments";
    const GmshTriangles t =
        skeleton_triangles(scene.geometry.skeleton, scene.geometry.mesh_size_m, where);
    SurfaceMesh surface{t.vertices, t.triangles};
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

bool needs_sampling(const wood::Scene& scene) {
  return scene.geometry.type != wood::Geometry::Type::box ||
         scene.fibers.type != wood::FiberField::Type::uniform;
}

Model build_scene_model(const wood::Scene& scene, const Numerics& numerics,
                        SamplingStatistics* statistics, SurfaceMesh* surface) {
  if (needs_sampling(scene)) return build_sampled_model(scene, numerics, statistics, surface);
  Model model = build_lattice_model(scene, numerics);
  if (surface) *surface = scene_surface(scene);
  return model;
}

Model build_sampled_model(const wood::Scene& scene, const Numerics& numerics,
                          SamplingStatistics* statistics, SurfaceMesh* surface_out) {
  const std::string file = scene.file.string();
  if (scene.geometry.type == wood::Geometry::Type::box && !scene.geometry.cutouts.empty())
    throw wood::SceneError(file +
                           ": geometry.cutouts: pbdwood fills a box with cutouts only on the "
                           "lattice, which needs uniform grain; give the notched shape as a "
                           "mesh instead");
  for (std::size_t s = 0; s < scene.supports.size(); ++s)
    if (!scene.supports[s].physical_group.empty())
      throw wood::SceneError(file + ": supports[" + std::to_string(s) +
                             "].physical_group: pbdwood selects regions by box only");
  for (std::size_t l = 0; l < scene.loads.size(); ++l)
    if (!scene.loads[l].physical_group.empty())
      throw wood::SceneError(file + ": loads[" + std::to_string(l) +
                             "].physical_group: pbdwood selects regions by box only");
  SurfaceMesh surface = scene_surface(scene);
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
  add_scene_handles(model, scene, h);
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
  if (surface_out) *surface_out = std::move(surface);
  return model;
}

}  // namespace pbdwood
