#pragma once
// `pbdwood prep`: a scene's particles, rods and groups, built as `pbdwood run` builds them, written
// for inspection in ParaView, with their counts and statistics in summary.json.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pbdwood/mesh/sampled_model.hpp"

namespace pbdwood {

struct PrepOptions {
  std::filesystem::path scene;
  std::filesystem::path out;
  bool progress = true;
};

/// Writes DIR/particles.vtp (the particles at rest with their volume, group size, rod and fibre
/// direction; the rods as polylines), DIR/groups.vtp (one line per pair of particles that share
/// a group) and DIR/summary.json. Returns the exit code as run_scene does.
int prep_scene(const PrepOptions& options);

/// The sampling's statistics as summary.json holds them (docs/outputs.md).
nlohmann::json sampling_json(const SamplingStatistics& s);

}  // namespace pbdwood
