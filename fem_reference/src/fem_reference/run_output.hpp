#pragma once
// The files of one run, written whole or not at all: everything goes into a hidden sibling of the
// output directory, which rank 0 renames into place only after the last file is complete (the
// steps are wood/staged_directory.hpp's, shared with pbdwood; this adds the MPI collectives).
//   DIR/series.pvd, DIR/solution_NNNN.pvtu + .vtu   ParaView series, one record per load step
//   DIR/curves.h5                                     load-displacement curve of every handle
//   DIR/summary.json                                  the contract shared with pbdwood
//   DIR/mesh.msh                                      a skeleton's generated tetrahedral mesh
#include <mpi.h>

#include <filesystem>
#include <functional>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/problem_settings.hpp"
#include "wood/scene.hpp"

namespace fem_reference {

class StagedDirectory {
 public:
  /// Collective. Creates `.NAME.partial-PID` next to `target` (PID of rank 0).
  StagedDirectory(std::filesystem::path target, MPI_Comm comm);
  /// Removes the staging directory unless commit() succeeded.
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& staging() const { return m_staging; }
  /// Collective. Replaces `target` (if it exists) by the staging directory.
  void commit();

 private:
  /// Runs `step` on rank 0 and rethrows its error message on every rank (collective).
  void root_then_broadcast(const std::function<void()>& step) const;

  std::filesystem::path m_target, m_staging;
  MPI_Comm m_comm;
  long m_pid = 0;  ///< of rank 0: names the staging directory
  bool m_committed = false;
};

/// HDF5 layout (rank 0 writes, serial HDF5 calls through deal.II's HDF5 wrappers):
///   /time_s [n], /newton_iterations [n], /linear_iterations [n], /dissipated_energy_J [n]
///   /handles/NAME/displacement_m [n x 3], /handles/NAME/reaction_force_N [n x 3], attr "kind"
/// with n = load_steps + 1 rows, row 0 the unloaded state. The dissipated energy is zero for
/// this elastic model and is written so that readers need not special-case it.
void write_curves_hdf5(const std::filesystem::path& file, const RunResult& result,
                       const wood::Scene& scene, MPI_Comm comm);

/// summary.json (rank 0 writes): method "fem", scene, wall_time_s, dofs, cells, ranks,
/// load_steps, newton_iterations, linear_iterations, loads / supports as
/// {name, displacement_m, reaction_force_N, peak_force_N}, fractured, max_damage,
/// max_crushing_strain [L, R, T], and the numerics used.
/// peak_force_N is the largest Euclidean norm of the reaction over the load steps.
void write_summary_json(const std::filesystem::path& file, const RunResult& result,
                        const wood::Scene& scene, const ProblemSettings& settings, MPI_Comm comm);

/// The whole `fem_reference run`: meshes a skeleton geometry (scene_with_skeleton_mesh, into
/// DIR/mesh.msh), solves the scene with `settings` and writes every file into
/// `out_dir` through a StagedDirectory. Collective; throws on any failure, leaving no `out_dir`
/// behind when none existed before (an existing one is left untouched).
RunResult run_to_directory(const wood::Scene& scene, ProblemSettings settings,
                           const std::filesystem::path& out_dir, MPI_Comm comm);

}  // namespace fem_reference
