// libFuzzer target for wood::parse_scene. Contract checked on every input:
//  - it returns a Scene or throws wood::SceneError whose what() is "FILE: ...", one line;
//  - any other exception aborts (so the fuzzer records the input), as do crashes, sanitizer
//    findings and hangs (-timeout);
//  - an accepted scene is usable: every number finite, every direction of unit length, the
//    uniform fibre frame a rotation, the material admissible.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "wood/material.hpp"
#include "wood/scene.hpp"

namespace {

namespace fs = std::filesystem;

/// The scene's file name (messages, and the directory relative mesh paths are taken from).
const fs::path k_scene = fs::path(PBDWOOD_FUZZ_SCRATCH) / "scene.json";

/// Tolerance on unit length and orthogonality of accepted directions: a few ulps of rounding
/// from the normalisation, far below the reader's 1e-6 orthogonality tolerance.
constexpr double k_unit_tol = 1e-12;

[[noreturn]] void violated(const std::string& what) {
  std::fprintf(stderr, "fuzz_parse_scene: contract violated: %s\n", what.c_str());
  std::abort();
}

template <class Derived>
void expect_finite(const Eigen::MatrixBase<Derived>& v, const char* what) {
  if (!v.allFinite()) violated(std::string(what) + " is not finite");
}

void expect_unit(const Eigen::Vector3d& v, const char* what) {
  expect_finite(v, what);
  if (!(std::abs(v.norm() - 1) <= k_unit_tol))
    violated(std::string(what) + " is not a unit vector");
}

void expect_finite(double x, const char* what) {
  if (!std::isfinite(x)) violated(std::string(what) + " is not finite");
}

void check_accepted(const wood::Scene& s) {
  expect_finite(s.geometry.size, "geometry.size");
  for (const wood::Box& b : s.geometry.cutouts) expect_finite(b.hi - b.lo, "geometry.cutouts");
  if (s.fibers.type == wood::FiberField::Type::uniform) {
    const Eigen::Matrix3d Q = s.fibers.frame_at(Eigen::Vector3d::Zero());
    expect_finite(Q, "fibre frame");
    if (!((Q.transpose() * Q - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= k_unit_tol &&
          Q.determinant() > 0))
      violated("uniform fibre frame is not a rotation");
  } else {
    expect_unit(s.fibers.axis, "fibers.axis");
    expect_finite(s.fibers.center, "fibers.center");
  }
  if (const std::string why = wood::check_admissible(s.material); !why.empty())
    violated("material accepted but not admissible: " + why);
  expect_finite(s.material.elastic.compliance(), "material compliance");
  expect_finite(s.material.elastic.stiffness(), "material stiffness");
  for (const wood::Support& sp : s.supports) {
    expect_finite(sp.box.hi - sp.box.lo, "support box");
    if (sp.type == wood::Support::Type::roller) expect_unit(sp.normal, "roller normal");
  }
  for (const wood::Load& l : s.loads) {
    expect_finite(l.value, "load value");
    expect_finite(l.box.hi - l.box.lo, "load box");
    expect_finite(l.ramp_factor(0.5 * s.end_time_s), "load ramp factor");
    if (l.components == wood::Components{}) violated("load prescribes no component");
    if (l.type == wood::Load::Type::force && l.components != wood::k_all_components)
      violated("force load with chosen components");
  }
  expect_finite(s.gravity, "gravity");
  if (s.ground) {
    expect_unit(s.ground->normal, "ground.normal");
    expect_finite(s.ground->offset_m, "ground.offset_m");
  }
  expect_finite(s.end_time_s, "end_time_s");
}

/// A number of awkward magnitude to put in place of `x`: a power of ten over the whole double
/// range, the double limits (largest, smallest normal and subnormal), int limits and their
/// neighbours, zeros, or x scaled by a power of ten. Only finite values: nlohmann writes a
/// non-finite number as null.
nlohmann::json extreme_number(const nlohmann::json& x, std::minstd_rand& rng) {
  using limits = std::numeric_limits<double>;
  const double sign = rng() % 2 ? -1.0 : 1.0;
  const auto power = [&] { return std::pow(10.0, int(rng() % 631) - 323); };  // 1e-323..1e307
  switch (rng() % 5) {
    case 0:
      return sign * power();
    case 1: {
      const double v[] = {limits::max(),
                          limits::min(),
                          limits::denorm_min(),
                          0.0,
                          -0.0,
                          1e100,
                          1e-100,
                          std::nextafter(1e100, 2e100),
                          std::nextafter(1e-100, 0.0)};
      return sign * v[rng() % std::size(v)];
    }
    case 2: {
      const std::int64_t v[] = {std::numeric_limits<int>::max(),
                                std::int64_t(std::numeric_limits<int>::max()) + 1,
                                std::numeric_limits<int>::min(),
                                std::int64_t(std::numeric_limits<int>::min()) - 1,
                                std::numeric_limits<std::int64_t>::max(),
                                std::numeric_limits<std::int64_t>::min(),
                                -1,
                                0};
      return v[rng() % std::size(v)];
    }
    case 3:
      return std::numeric_limits<std::uint64_t>::max() - rng() % 2;
    default: {
      const double y = x.get<double>() * power();
      return std::isfinite(y) ? nlohmann::json(y) : nlohmann::json(sign * limits::max());
    }
  }
}

}  // namespace

/// Half the mutations are libFuzzer's own byte-level ones (with scene.dict). The other half parse
/// the input as JSON and replace one of its numbers by an extreme one: byte mutations rarely turn
/// a fibre component 1 into 1e300, and a number that overflows something downstream is the
/// failure class this reader guards against.
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);
extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int seed) {
  std::minstd_rand rng(seed);
  if (rng() % 2) return LLVMFuzzerMutate(data, size, max_size);
  nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
  if (doc.is_discarded()) return LLVMFuzzerMutate(data, size, max_size);
  std::vector<nlohmann::json*> numbers, open{&doc};
  while (!open.empty()) {
    nlohmann::json* v = open.back();
    open.pop_back();
    if (v->is_number()) numbers.push_back(v);
    if (v->is_structured())
      for (auto& c : *v) open.push_back(&c);
  }
  if (numbers.empty()) return LLVMFuzzerMutate(data, size, max_size);
  nlohmann::json& target = *numbers[rng() % numbers.size()];
  target = extreme_number(target, rng);
  const std::string out = doc.dump();
  if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // One readable mesh file beside the scene, so that {"type": "mesh", "file": "beam.msh"} passes
  // the reader (it checks the file exists and opens; the format is fem_reference's concern).
  fs::create_directories(k_scene.parent_path());
  std::ofstream(k_scene.parent_path() / "beam.msh") << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check_accepted(wood::parse_scene(text, k_scene));
  } catch (const wood::SceneError& e) {
    const std::string msg = e.what();
    if (msg.rfind(k_scene.string() + ": ", 0) != 0)
      violated("SceneError without the file name: " + msg);
    if (msg.find_first_of("\r\n") != std::string::npos)
      violated("SceneError message spans lines: " + msg);
  } catch (const std::exception& e) {
    violated(std::string("parse_scene threw ") + typeid(e).name() +
             ", not SceneError: " + e.what());
  } catch (...) {
    violated("parse_scene threw a non-std exception");
  }
  return 0;
}
