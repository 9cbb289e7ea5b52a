#pragma once
// An output directory that appears whole or not at all, shared by pbdwood and fem_reference.
// Everything is written into a hidden sibling `.NAME.partial-PID`, which is renamed into place
// only after the last file is complete (replacing an earlier run's directory); a run that fails
// removes the sibling. The free functions are the steps, so that the MPI program can run them on
// one rank and broadcast the outcome; StagedDirectory is the serial RAII form.
#include <filesystem>

namespace wood {

/// `final_dir` without a trailing separator ("out/" -> "out").
std::filesystem::path normalised_directory(const std::filesystem::path& final_dir);
/// The hidden sibling `PARENT/.NAME<tag><pid>` of `final_dir` (tag e.g. ".partial-").
std::filesystem::path hidden_sibling(const std::filesystem::path& final_dir, const char* tag,
                                     long pid);
/// Creates the parent of `staging` and `staging` itself, fresh and empty. Throws
/// std::runtime_error naming the path that could not be created.
void create_staging_directory(const std::filesystem::path& staging);
/// Moves `staging` to `final_dir`; an existing `final_dir` is first moved aside and removed
/// only after the move succeeded. Throws std::runtime_error naming the path.
void commit_staging_directory(const std::filesystem::path& staging,
                              const std::filesystem::path& final_dir, long pid);

class StagedDirectory {
 public:
  /// Creates `.NAME.partial-PID` next to `final_dir` (PID of this process).
  explicit StagedDirectory(const std::filesystem::path& final_dir);
  /// Removes the staging directory unless commit() succeeded.
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// Where to write now.
  const std::filesystem::path& staging() const { return m_staging; }
  /// Moves the staging directory to the final path.
  void commit();

 private:
  std::filesystem::path m_final, m_staging;
  long m_pid;
  bool m_committed = false;
};

}  // namespace wood
