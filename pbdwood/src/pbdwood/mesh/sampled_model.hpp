#pragma once
// Builds a model from any solid: a mesh geometry's surface (read and checked), or a box filled
// the same way where its grain is not uniform. Fill and grow places the particles and rods
// (fibre_sampling.hpp), the clipped Voronoi cells give each particle its volume and its group,
// the one ring (voronoi_cells.hpp), and finish_model the constraints and their stiffness.
#include <string>

#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/model/model.hpp"
#include "pbdwood/solver/numerics.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// What the sampling made, for summary.json and for inspection.
struct SamplingStatistics {
  int particles = 0;
  int rods = 0;      ///< chains of two or more particles
  int unrodded = 0;  ///< particles on no rod
  double mean_rod_particles = 0;
  int group_min = 0, group_max = 0;  ///< members per group, the centre included
  double group_mean = 0;
  int clipped_cells = 0;           ///< Voronoi cells the surface crosses
  double solid_volume_m3 = 0;      ///< enclosed by the surface
  double cell_volume_m3 = 0;       ///< sum of the clipped cells
  double mean_edge_angle_rad = 0;  ///< rod edges against the fibre field at their midpoints
  double max_edge_angle_rad = 0;
};

/// The closed surface of the scene's solid, checked (check_closed_surface): a mesh file's (read,
/// never repaired), a skeleton's (meshed by gmsh, oriented outward; its free ends and bark named
/// where a region needs them), a box's (without its cutouts, box_without). Throws
/// wood::SceneError naming the scene file and the key for a surface that cannot bound a solid.
SurfaceMesh scene_surface(const wood::Scene& scene);

/// A region named by `physical_group` holds the particles whose Voronoi cells touch the faces of
/// that physical surface (of a gmsh .msh surface file, or a skeleton's named ends and bark).
/// Throws wood::SceneError naming the scene file and the key for a surface that cannot bound a
/// solid (scene_surface), a box with cutouts (sampled only as a mesh), a physical group the
/// surface does not have (listing those it has), or a sampling with fewer than two particles.
Model build_sampled_model(const wood::Scene& scene, const Numerics& numerics,
                          SamplingStatistics* statistics = nullptr);

/// The same on the scene's surface made beforehand by scene_surface (to write it out as well).
Model build_sampled_model(const wood::Scene& scene, const SurfaceMesh& surface,
                          const Numerics& numerics, SamplingStatistics* statistics = nullptr);

/// True if the scene needs build_sampled_model: a mesh geometry, or grain that is not uniform.
bool needs_sampling(const wood::Scene& scene);

/// The model of a scene: sampled where needs_sampling says so (filling in `statistics`), else
/// the lattice (leaving `statistics` untouched). `surface`, if given, receives the solid's surface
/// (scene_surface), which the Voronoi fracture mesh is clipped to.
Model build_scene_model(const wood::Scene& scene, const Numerics& numerics,
                        SamplingStatistics* statistics = nullptr, SurfaceMesh* surface = nullptr);

}  // namespace pbdwood
