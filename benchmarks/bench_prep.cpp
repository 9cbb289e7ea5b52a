// Mesh preprocessing of scenes/tree-small.json, a trunk with five limbs (wood/skeleton.hpp),
// end to end as build_sampled_model does it: the gmsh surface of the skeleton, its checks, fill
// and grow, the clipped Voronoi cells, groups, rods and colourings; then the Voronoi fracture mesh
// of the sampled model (mesh/voronoi_fracture_mesh.hpp) on its own.
//   build/benchmarks/bench_prep --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <string>

#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"
#include "pbdwood/mesh/voronoi_fracture_mesh.hpp"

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

/// The fracture mesh of the tree sampled at state.range(0) tenths of a millimetre: the voro++
/// cells, the partition of the surface and the clipping of the cells it cuts.
void BM_FractureMeshTree(benchmark::State& state) {
  const wood::Scene scene = wood::load_scene(std::string(PBDWOOD_SCENES_DIR) + "/tree-small.json");
  pbdwood::Numerics numerics = pbdwood::resolve_numerics(scene);
  numerics.spacing_m = 1e-4 * static_cast<double>(state.range(0));
  const pbdwood::SurfaceMesh surface = pbdwood::scene_surface(scene);
  const pbdwood::Model m = pbdwood::build_sampled_model(scene, surface, numerics);
  int clipped = 0, triangles = 0;
  for (auto _ : state) {
    const pbdwood::FractureMesh mesh = pbdwood::scene_fracture_mesh(scene, numerics, m, surface);
    clipped = 0;
    for (char c : mesh.clipped) clipped += c;
    triangles = mesh.triangle_count();
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["particles"] = m.particles.size();
  state.counters["clipped"] = clipped;
  state.counters["triangles"] = triangles;
}

/// All of the preprocessing a scene with `pbd.voronoi_mesh` asks for, as `pbdwood prep` runs it:
/// the surface, the sampled model and its fracture mesh.
void BM_PrepareTree(benchmark::State& state) {
  const wood::Scene scene = wood::load_scene(std::string(PBDWOOD_SCENES_DIR) + "/tree-small.json");
  pbdwood::Numerics numerics = pbdwood::resolve_numerics(scene);
  numerics.spacing_m = 1e-4 * static_cast<double>(state.range(0));
  int particles = 0;
  for (auto _ : state) {
    const pbdwood::SurfaceMesh surface = pbdwood::scene_surface(scene);
    const pbdwood::Model m = pbdwood::build_sampled_model(scene, surface, numerics);
    const pbdwood::FractureMesh mesh = pbdwood::scene_fracture_mesh(scene, numerics, m, surface);
    particles = m.particles.size();
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["particles"] = particles;
}

/// The voro++ cells of the same sampling, classified against the bark and cut by its planes where
/// it is convex (voro_cells): the part of the fracture mesh that needs no corefinement.
void BM_VoroCellsTree(benchmark::State& state) {
  const wood::Scene scene = wood::load_scene(std::string(PBDWOOD_SCENES_DIR) + "/tree-small.json");
  pbdwood::Numerics numerics = pbdwood::resolve_numerics(scene);
  numerics.spacing_m = 1e-4 * static_cast<double>(state.range(0));
  const pbdwood::SurfaceMesh surface = pbdwood::scene_surface(scene);
  const pbdwood::Model m = pbdwood::build_sampled_model(scene, surface, numerics);
  const pbdwood::SolidRegion solid(surface);
  int cut = 0, crossed = 0;
  for (auto _ : state) {
    const std::vector<pbdwood::VoroCell> cells = pbdwood::voro_cells(
        m.particles.rest_x, solid, pbdwood::FibreSamplingRule::reach * numerics.spacing_m);
    cut = crossed = 0;
    for (const pbdwood::VoroCell& c : cells) {
      cut += c.fit == pbdwood::CellFit::cut;
      crossed += c.fit == pbdwood::CellFit::crossed;
    }
    benchmark::DoNotOptimize(cells);
  }
  state.counters["particles"] = m.particles.size();
  state.counters["cut"] = cut;
  state.counters["crossed"] = crossed;
}

}  // namespace

BENCHMARK(BM_VoroCellsTree)->Arg(80)->Arg(53)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_SampleTree)->Arg(80)->Arg(53)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_FractureMeshTree)
    ->Arg(80)
    ->Arg(53)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_PrepareTree)->Arg(80)->Arg(53)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
