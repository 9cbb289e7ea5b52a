// The output contract shared by both programs: a directory appears whole or not at all.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "wood/staged_directory.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_root(const std::string& name) {
  const fs::path root =
      fs::temp_directory_path() / ("wood_staged_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  return root;
}

void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::string s;
  std::getline(in, s);
  return s;
}

}  // namespace

TEST(StagedDirectory, AppearsOnlyOnCommit) {
  const fs::path root = fresh_root("commit");
  const fs::path out = root / "nested" / "out";
  {
    wood::StagedDirectory dir(out);
    EXPECT_EQ(dir.staging().parent_path(), out.parent_path());
    EXPECT_EQ(dir.staging().filename().string().rfind(".out.partial-", 0), 0u);
    write(dir.staging() / "a.txt", "new");
    EXPECT_FALSE(fs::exists(out));
    dir.commit();
  }
  EXPECT_EQ(read(out / "a.txt"), "new");
  EXPECT_EQ(std::distance(fs::directory_iterator(out.parent_path()), fs::directory_iterator{}), 1);
  fs::remove_all(root);
}

TEST(StagedDirectory, UncommittedLeavesNothingAndKeepsTheOldRun) {
  const fs::path root = fresh_root("abort");
  const fs::path out = root / "out";
  fs::create_directories(out);
  write(out / "a.txt", "old");
  try {
    wood::StagedDirectory dir(out.string() + "/");  // a trailing separator names the same directory
    write(dir.staging() / "a.txt", "half");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read(out / "a.txt"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator{}), 1);
  fs::remove_all(root);
}

TEST(StagedDirectory, CommitReplacesAnEarlierRunWhole) {
  const fs::path root = fresh_root("replace");
  const fs::path out = root / "out";
  fs::create_directories(out);
  write(out / "stale.txt", "old");
  wood::StagedDirectory dir(out);
  write(dir.staging() / "a.txt", "new");
  dir.commit();
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_EQ(read(out / "a.txt"), "new");
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator{}), 1);
  fs::remove_all(root);
}

TEST(StagedDirectory, UnwritableParentIsReportedWithItsPath) {
  const fs::path root = fresh_root("unwritable");
  write(root / "file", "x");  // a regular file cannot be a parent directory
  try {
    wood::StagedDirectory dir(root / "file" / "out");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((root / "file").string()), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}
