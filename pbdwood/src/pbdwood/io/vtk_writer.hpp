#pragma once
// ParaView output: one .vtp per frame (particles as vertices, rods as polylines over the same
// points) and a series.pvd that lists them with their times.
#include <filesystem>
#include <string>
#include <vector>

#include "pbdwood/model/model.hpp"

namespace pbdwood {

/// Writes particles (displacement, velocity, group strain and stress in the fibre frame, inverse
/// mass) and rods of `model` to `file` (.vtp, binary appended). Throws std::runtime_error.
void write_vtp(const std::filesystem::path& file, const Model& model);

class PvdSeries {
 public:
  void add(double time, const std::string& relative_file) {
    m_entries.push_back({time, relative_file});
  }
  void write(const std::filesystem::path& file) const;

 private:
  struct Entry {
    double time;
    std::string file;
  };
  std::vector<Entry> m_entries;
};

}  // namespace pbdwood
