#pragma once
// `pbdwood prep`: a scene's particles, rods and groups, built as `pbdwood run` builds them, written
// for inspection in ParaView, with their counts and statistics in summary.json.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pbdwood/io/vtk_writer.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/voronoi_fracture_mesh.hpp"

namespace pbdwood {

struct PrepOptions {
  std::filesystem::path scene;
  std::filesystem::path out;
  bool progress = true;
};

/// Writes DIR/particles.vtp (the particles at rest with their volume, group size, rod and fibre
/// direction; the rods as polylines), DIR/groups.vtp (one line per pair of particles that share
/// a group), with pbd.voronoi_mesh DIR/voronoi.vtu (the Voronoi fracture mesh at rest), and
/// DIR/summary.json. Returns the exit code as run_scene does.
int prep_scene(const PrepOptions& options);

/// The sampling's statistics as summary.json holds them (docs/outputs.md).
nlohmann::json sampling_json(const SamplingStatistics& s);

/// The fracture mesh's statistics as summary.json holds them (docs/outputs.md).
nlohmann::json fracture_mesh_json(const FractureMeshStatistics& s);

/// The cell data of the fracture mesh's .vtu files: per cell (= particle) its volume [m^3] and
/// the state of its particle's group (group_state_arrays, with the fracture's fields if given).
std::vector<VtpArray> fracture_cell_data(const FractureMesh& mesh, const Model& model,
                                         const Fracture* fracture = nullptr);

}  // namespace pbdwood
