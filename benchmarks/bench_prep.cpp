// Mesh preprocessing: a closed surface to a model (read and check the surface, fill and grow,
// clipped Voronoi cells, groups, rods, colourings), build_sampled_model end to end. The body is a
// round branch 1 m long and 0.1 m across as a 64-sided prism, with straight grain along it.
//   build/benchmarks/bench_prep --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "pbdwood/mesh/sampled_model.hpp"

namespace {

namespace fs = std::filesystem;

/// The 64-sided prism of radius 0.05 m along x from 0 to 1 m, as an OBJ file.
fs::path branch_obj() {
  const fs::path dir = fs::temp_directory_path() / "pbdwood_bench_prep";
  fs::create_directories(dir);
  const fs::path p = dir / "branch.obj";
  std::ofstream f(p);
  const int n = 64;
  for (int e = 0; e < 2; ++e)
    for (int k = 0; k < n; ++k)
      f << "v " << e << " " << 0.05 * std::cos(2 * M_PI * k / n) << " "
        << 0.05 * std::sin(2 * M_PI * k / n) << "\n";
  f << "v 0 0 0\nv 1 0 0\n";
  for (int k = 0; k < n; ++k) {
    const int a = k + 1, b = (k + 1) % n + 1;  // OBJ counts from 1
    f << "f " << a << " " << b << " " << n + b << "\nf " << a << " " << n + b << " " << n + a
      << "\nf " << 2 * n + 1 << " " << b << " " << a << "\nf " << 2 * n + 2 << " " << n + a << " "
      << n + b << "\n";
  }
  return p;
}

/// state.range(0): the spacing in tenths of a millimetre.
void BM_SampleBranch(benchmark::State& state) {
  const fs::path obj = branch_obj();
  const wood::Scene scene = wood::parse_scene(
      R"({"name": "branch", "geometry": {"type": "mesh", "file": ")" + obj.string() +
          R"("}, "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
          "material": {"preset": "sitka-spruce"}, "end_time_s": 1})",
      obj.parent_path() / "branch.json");
  pbdwood::Numerics numerics;
  numerics.spacing_m = 1e-4 * static_cast<double>(state.range(0));
  int particles = 0;
  for (auto _ : state) {
    pbdwood::Model m = pbdwood::build_sampled_model(scene, numerics);
    particles = m.particles.size();
    benchmark::DoNotOptimize(m);
  }
  state.counters["particles"] = particles;
}

}  // namespace

BENCHMARK(BM_SampleBranch)->Arg(100)->Arg(55)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_MAIN();
