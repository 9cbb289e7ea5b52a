#include "wood/staged_directory.hpp"

#include <unistd.h>

#include <stdexcept>
#include <string>
#include <system_error>

namespace wood {

namespace fs = std::filesystem;

fs::path normalised_directory(const fs::path& final_dir) {
  return final_dir.filename().empty() ? final_dir.parent_path() : final_dir;
}

fs::path hidden_sibling(const fs::path& final_dir, const char* tag, long pid) {
  const fs::path dir = normalised_directory(final_dir);
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on chained string operator+ here.
  std::string name = ".";
  name += dir.filename().string();
  name += tag;
  name += std::to_string(pid);
  return parent / name;
}

void create_staging_directory(const fs::path& staging) {
  std::error_code ec;
  fs::create_directories(staging.parent_path(), ec);
  if (ec)
    throw std::runtime_error(staging.parent_path().string() +
                             ": cannot create the output's parent: " + ec.message());
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec) || ec)
    throw std::runtime_error(staging.string() +
                             ": cannot create: " + (ec ? ec.message() : std::string("it exists")));
}

void commit_staging_directory(const fs::path& staging, const fs::path& final_dir, long pid) {
  const fs::path target = normalised_directory(final_dir);
  std::error_code ec;
  fs::path old;
  if (fs::exists(target)) {
    old = hidden_sibling(target, ".old-", pid);
    fs::remove_all(old, ec);
    fs::rename(target, old, ec);
    if (ec) throw std::runtime_error(target.string() + ": cannot replace: " + ec.message());
  }
  fs::rename(staging, target, ec);
  if (ec) {
    std::error_code restore;
    if (!old.empty()) fs::rename(old, target, restore);
    throw std::runtime_error(target.string() +
                             ": cannot move the output into place: " + ec.message());
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

StagedDirectory::StagedDirectory(const fs::path& final_dir)
    : m_final(normalised_directory(final_dir)), m_pid(static_cast<long>(::getpid())) {
  m_staging = hidden_sibling(m_final, ".partial-", m_pid);
  create_staging_directory(m_staging);
}

StagedDirectory::~StagedDirectory() {
  if (m_committed) return;
  std::error_code ec;
  fs::remove_all(m_staging, ec);
}

void StagedDirectory::commit() {
  commit_staging_directory(m_staging, m_final, m_pid);
  m_committed = true;
}

}  // namespace wood
