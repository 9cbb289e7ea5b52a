// Mesh preprocessing of scenes/tree-small.json, a trunk with five limbs (wood/skeleton.hpp),
// end to end as build_sampled_model does it: the gmsh surface of the skeleton, its checks, fill
// and grow, the clipped Voronoi cells, groups, rods and colourings.
//   build/benchmarks/bench_prep --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <string>

#include "pbdwood/mesh/sampled_model.hpp"

namespace {

/// state.range(0): the spacing in tenths of a millimetre.
void BM_SampleTree(benchmark::State& state) {
  const wood::Scene scene = wood::load_scene(std::string(PBDWOOD_SCENES_DIR) + "/tree-small.json");
  pbdwood::Numerics numerics = pbdwood::resolve_numerics(scene);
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

BENCHMARK(BM_SampleTree)->Arg(80)->Arg(53)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_MAIN();
