// Throughput of the PBD kernels and of whole substeps, on lattice beams of spruce.
//   group projections/s (shape matching with the orientation term),
//   rod segment projections/s (stretch-shear + bend-twist, direct and Gauss-Seidel),
//   time per substep (all constraints, one iteration) against particle count,
//   bytes per particle of the whole model;
//   the global solver's interactive frame and static solve against particle count.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/kernel_dispatch.hpp"
#include "pbdwood/constraints/rod_direct_solver.hpp"
#include "pbdwood/constraints/shape_matching.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/colour_sweep.hpp"
#include "pbdwood/solver/fracture.hpp"
#include "pbdwood/solver/group_failure.hpp"
#include "pbdwood/solver/solver.hpp"

namespace {

using namespace pbdwood;

/// The bodies the benchmarks run on, 1 cm cells of spruce, clamped at x = 0:
///  - beam: about n particles, 10 : 1 : 1 cells; its interior groups have 19 members (the
///    particle and its 18 face and edge neighbours), 16.9 on average on the 10 k beam;
///  - plank: a board two cells thick, 2 : 1 in plan, about n particles; every group has the
///    particle, its 8 in-plane and 5 out-of-plane face and edge neighbours, 14 members in the
///    interior (13.8 on average at 10 k): the group size the shape-matching figures are set
///    for;
///  - refined: the example cantilever's 0.5 x 0.05 x 0.05 m beam at the spacing that gives about
///    n particles (1 cm at 1.25 k, 0.5 cm at 10 k, 0.23 cm at 106 k): the same body and load at
///    every size, so the solver's iterations stay put and the time shows its cost per particle.
enum class Body { beam, plank, refined };
Model lattice_body(int n, Numerics& numerics, Body body = Body::beam) {
  double h = 0.01;
  Eigen::Vector3i cells;
  if (body == Body::beam || body == Body::refined) {
    const int side = std::max(2, static_cast<int>(std::round(std::cbrt(n / 10.0))));
    cells = {10 * side, side, side};
    if (body == Body::refined) h = 0.05 / side;
  } else {
    const int width = std::max(1, static_cast<int>(std::round(std::sqrt(n / 4.0))));
    cells = {2 * width, width, 2};
  }
  std::ostringstream text;
  text << R"({"name": "bench", "geometry": {"type": "box", "size": [)" << cells[0] * h << ", "
       << cells[1] * h << ", " << cells[2] * h
       << R"(]}, "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
          "material": {"preset": "sitka-spruce"},
          "supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [)"
       << h << R"(, 10, 10]]}],
          "end_time_s": 1})";
  const wood::Scene scene = wood::parse_scene(text.str(), "bench.json");
  numerics.spacing_m = h;
  // The kernel and substep benchmarks time the Gauss-Seidel solver; BM_Global* set their own.
  numerics.method = Numerics::Method::gauss_seidel;
  numerics.dt_s = 1e-3;
  numerics.substeps = 30;
  numerics.iterations = 1;
  Model m = build_lattice_model(scene, numerics);
  // A small bend so that every kernel does real work.
  for (int i = 0; i < m.particles.size(); ++i)
    m.particles.x(2, i) += 1e-4 * std::pow(m.particles.x(0, i), 2);
  return m;
}

void set_threads(benchmark::State& state) { omp_set_num_threads(static_cast<int>(state.range(1))); }

void BM_ShapeMatchingGroups(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  ShapeMatchingGroups& G = m.groups;
  const double h = n.substep_s();
  for (auto _ : state) {
#pragma omp parallel
    sweep_colours(G.colour_offsets, 1, [&](int g, int) {
      project_shape_matching_group(G, g, m.particles, h, n.rotation_iterations);
    });
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * G.size());
  state.counters["members_per_group"] = double(G.member_count()) / G.size();
  state.counters["member_projections_per_s"] = benchmark::Counter(
      double(state.iterations()) * G.member_count(), benchmark::Counter::kIsRate);
}

/// The same sweep through the batched kernel, as the solver runs it, with range(2) = 4 or 8
/// groups per call (one per SIMD lane); the solver takes 8 where the CPU has AVX-512, else 4
/// (Solver::m_group_lanes). only_iteration: the sweep reads no multiplier and writes
/// none back (MultiplierUse with an all-zero keep mask), else it reads and writes them all.
void shape_matching_batched_sweep(benchmark::State& state, bool only_iteration,
                                  Body body = Body::beam) {
  set_threads(state);
  const int lanes = static_cast<int>(state.range(2));
  if (lanes == kWideGroupBatch && !wide_kernels_supported()) {
    state.SkipWithError("this CPU has no AVX-512 (x86-64-v4): 8-lane kernel not available");
    return;
  }
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n, body);
  ShapeMatchingGroups& G = m.groups;
  const double h = n.substep_s();
  const std::vector<unsigned char> keep_none(G.size(), 0);
  const MultiplierUse use =
      only_iteration ? MultiplierUse{true, keep_none.data()} : MultiplierUse{};
  for (auto _ : state) {
#pragma omp parallel
    sweep_colours(G.colour_offsets, lanes, [&](int first, int last) {
      project_shape_matching_batch(G, first, last - first, m.particles, h, n.rotation_iterations,
                                   use, lanes);
    });
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * G.size());
  state.counters["members_per_group"] = double(G.member_count()) / G.size();
  state.counters["member_projections_per_s"] = benchmark::Counter(
      double(state.iterations()) * G.member_count(), benchmark::Counter::kIsRate);
  int batches = 0;  // calls per sweep (colour tails make some batches partial)
  for (std::size_t c = 0; c + 1 < G.colour_offsets.size(); ++c)
    batches += (G.colour_offsets[c + 1] - G.colour_offsets[c] + lanes - 1) / lanes;
  state.counters["groups_per_call"] = double(G.size()) / batches;
  state.counters["colours"] = double(G.colour_offsets.size() - 1);  // a barrier each
}

/// An iteration that reads and writes every multiplier: a substep's second or later iteration
/// (the reference preset's second), the general case.
void BM_ShapeMatchingGroupsBatched(benchmark::State& state) {
  shape_matching_batched_sweep(state, false);
}

/// A substep's only iteration inside a step: no multiplier is read (they start at zero) and none
/// is written (nothing reads them; this beam has no displacement handle). 59 of the interactive
/// preset's 60 substeps per frame run this.
void BM_ShapeMatchingGroupsBatchedOnlyIteration(benchmark::State& state) {
  shape_matching_batched_sweep(state, true);
}

/// BM_ShapeMatchingGroupsBatched on the plank: groups of about 14 members.
void BM_ShapeMatchingGroupsBatchedPlank(benchmark::State& state) {
  shape_matching_batched_sweep(state, false, Body::plank);
}

void BM_RodSegmentsDirect(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  RodSet& rods = m.rods;
  const double h = n.substep_s();
  for (auto _ : state) {
#pragma omp parallel for schedule(dynamic, 4)
    for (int r = 0; r < static_cast<int>(rods.rods.size()); ++r)
      solve_rod_direct(rods, r, m.particles, h);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * rods.stretch_shear.size());
}

/// The same solves through the batched kernel (kRodDirectBatch rods per call), as the solver
/// runs them.
void BM_RodSegmentsDirectBatched(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  RodSet& rods = m.rods;
  const RodDirectBatches plan = plan_rod_direct_batches(rods);
  const int batches = static_cast<int>(plan.batches.size());
  const double h = n.substep_s();
  for (auto _ : state) {
#pragma omp parallel for schedule(static)
    for (int t = 0; t < plan.tasks(); ++t) {
      if (t < batches)
        solve_rods_direct_batch(rods, plan.batches[t], m.particles, h);
      else
        solve_rod_direct(rods, plan.scalar_rods[t - batches], m.particles, h);
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * rods.stretch_shear.size());
  state.counters["rods_per_call"] = double(rods.rods.size()) / plan.tasks();
}

void BM_RodSegmentsGaussSeidel(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  RodSet& rods = m.rods;
  RodEdges& e = rods.edges;
  Particles& p = m.particles;
  const double h = n.substep_s();
  for (auto _ : state) {
#pragma omp parallel
    {
      sweep_colours(rods.ss_colours, 1, [&](int k, int) {
        const StretchShearConstraint& s = rods.stretch_shear[k];
        project_stretch_shear(p.x.col(s.p0), p.x.col(s.p1), p.inv_mass[s.p0], p.inv_mass[s.p1],
                              e.q[s.edge], e.inv_inertia[s.edge], s.rest_length, s.compliance, h,
                              rods.lambda_ss.col(k));
      });
      sweep_colours(rods.bt_colours, 1, [&](int k, int) {
        const BendTwistConstraint& b = rods.bend_twist[k];
        project_bend_twist(e.q[b.e0], e.inv_inertia[b.e0], e.q[b.e1], e.inv_inertia[b.e1],
                           b.rest_darboux, b.compliance, h, rods.lambda_bt.col(k));
      });
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * rods.stretch_shear.size());
}

/// The same sweeps through the batched kernels (kRodBatch constraints per SIMD batch, 16 batches
/// per call of the range kernels), as the solver runs them.
void BM_RodSegmentsGaussSeidelBatched(benchmark::State& state) {
  set_threads(state);
  constexpr int kChunk = 16 * kRodBatch;  // the solver's kRodChunk
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  RodSet& rods = m.rods;
  const double h = n.substep_s();
  for (auto _ : state) {
#pragma omp parallel
    {
      sweep_colours(rods.ss_colours, kChunk, [&](int first, int last) {
        project_stretch_shear_range(rods, m.particles, first, last, h);
      });
      sweep_colours(rods.bt_colours, kChunk,
                    [&](int first, int last) { project_bend_twist_range(rods, first, last, h); });
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * rods.stretch_shear.size());
}

/// Bytes held by the model's arrays, per particle (capacity, not size, of every container).
double model_bytes(const Model& m) {
  auto mat = [](const auto& a) { return double(a.size()) * sizeof(double); };
  auto vec = [](const auto& v) {
    return double(v.capacity()) * sizeof(typename std::decay_t<decltype(v)>::value_type);
  };
  const Particles& p = m.particles;
  double b = mat(p.rest_x) + mat(p.x) + mat(p.x_prev) + mat(p.v) + mat(p.omega) + mat(p.force) +
             mat(p.mass) + mat(p.inv_mass) + mat(p.radius) + mat(p.inv_inertia) + vec(p.q) +
             vec(p.q_prev);
  const ShapeMatchingGroups& G = m.groups;
  b += vec(G.offsets) + vec(G.members) + vec(G.centre) + mat(G.rest_centroid) + vec(G.lambda) +
       vec(G.lambda_block) + vec(G.lambda_lane) + mat(G.kappa) + vec(G.rest_frame) +
       vec(G.rest_moment_inv) + vec(G.rotation) + vec(G.colour_offsets);
  const RodSet& r = m.rods;
  b += vec(r.edges.rest_q) + vec(r.edges.q) + vec(r.edges.q_prev) + mat(r.edges.omega) +
       mat(r.edges.inertia) + mat(r.edges.inv_inertia) + mat(r.edges.torque) +
       vec(r.stretch_shear) + vec(r.bend_twist) + vec(r.coupling) + mat(r.lambda_ss) +
       mat(r.lambda_bt) + mat(r.lambda_c) + vec(r.rods) + vec(r.chain) + vec(r.items) +
       vec(r.item_offsets);
  return b;
}

/// Time per substep inside a step (manual time: a step of 10 substeps, then the blow-up guard,
/// divided by 10), as a run spends it: within a step the last iteration leaves the group
/// multipliers that nothing reads unwritten (Solver::project), which the public substep() does
/// not (it writes every multiplier, as a step's last substep does).
void BM_Substep(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  n.substeps = 10;
  Solver solver(m, n);
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    solver.step();
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    state.SetIterationTime(elapsed.count() / n.substeps);
  }
  state.counters["particles"] = m.particles.size();
  // The model's arrays plus the solver's rod batch plan (its per-thread scratch, sized by the
  // longest rod, is not per particle and not counted).
  state.counters["bytes_per_particle"] =
      (model_bytes(m) + double(solver.rod_batches().bytes())) / m.particles.size();
}

/// One frame (numerics.substeps = 30 substeps, then the blow-up guard), against 30 x BM_Substep.
void BM_Frame(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  Solver solver(m, n);
  for (auto _ : state) solver.step();
  state.counters["substeps"] = n.substeps;
}

/// The global solver's interactive preset (one implicit step per 60 Hz frame, tolerance 1e-3) on
/// the body of `particles` particles at rest under gravity: its numerics into n, the model out.
Model interactive_body(int particles, Numerics& n, Body body) {
  Model m = lattice_body(particles, n, body);
  m.particles.x = m.particles.rest_x;
  n.method = Numerics::Method::global;
  n.dt_s = 1.0 / 60.0;
  n.substeps = 1;
  n.damping_per_s = 50;
  n.tolerance = 1e-3;
  m.gravity = Eigen::Vector3d(0, 0, -9.81);
  return m;
}

/// The global solver's interactive preset (interactive_body) on the beam swinging under gravity
/// that reverses every 0.5 s (30 frames), so that every frame is a dynamic one: mean wall time per
/// frame after the first (which sets the preconditioner up), with the Newton and Krylov iterations
/// it took, and the bytes per particle of the model, the solver's workspace and its preconditioner.
void global_frame(benchmark::State& state, Body body) {
  set_threads(state);
  Numerics n;
  Model m = interactive_body(static_cast<int>(state.range(0)), n, body);
  Solver solver(m, n);
  solver.step();  // the preconditioner's set-up (BM_GlobalStatic includes it)
  long frames = 1;
  for (auto _ : state) {
    if (frames > 0 && frames % 30 == 0) m.gravity = -m.gravity;
    solver.step();
    ++frames;
  }
  const ConvergenceLog& c = solver.convergence();
  long newton = 0, krylov = 0;
  for (int k : c.newton_iterations) newton += k;
  for (int k : c.krylov_iterations) krylov += k;
  state.counters["particles"] = m.particles.size();
  state.counters["newton_per_frame"] = static_cast<double>(newton) / std::max(1L, frames);
  state.counters["krylov_per_newton"] = static_cast<double>(krylov) / std::max(1L, newton);
  state.counters["bytes_per_particle"] =
      (model_bytes(m) + double(solver.global_solver()->memory_bytes())) / m.particles.size();
  state.counters["solver_bytes_per_particle"] =
      double(solver.global_solver()->memory_bytes()) / m.particles.size();
  state.counters["preconditioner_bytes_per_particle"] =
      double(solver.global_solver()->preconditioner().memory_bytes()) / m.particles.size();
  state.counters["coarse_block_cells"] =
      solver.global_solver()->preconditioner().coarse().block_cells();
}

void BM_GlobalFrame(benchmark::State& state) { global_frame(state, Body::beam); }
void BM_GlobalFrameRefined(benchmark::State& state) { global_frame(state, Body::refined); }

/// Fracture's test of every group (solver/group_failure.hpp: stress in the fibre frame and the
/// failure index of each mode), on BM_GlobalFrame's beam after 10 of its frames: time per
/// evaluation of all groups, to compare with BM_GlobalFrame's time per frame in the same run.
void BM_GroupFailure(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = interactive_body(static_cast<int>(state.range(0)), n, Body::beam);
  Solver solver(m, n);
  for (int k = 0; k < 10; ++k) solver.step();
  GroupFailure failure;
  for (auto _ : state) {
    evaluate_group_failure(m, failure);
    benchmark::DoNotOptimize(failure.index.data());
  }
  state.counters["particles"] = m.particles.size();
  state.counters["largest_index"] = failure.index.maxCoeff();
}

/// Fracture's whole update after a step (solver/fracture.hpp), on BM_GroupFailure's beam where
/// nothing fails: the test of every group and the update's bookkeeping, what fracture adds to
/// every frame. Time per update, to compare with BM_GlobalFrame's time per frame in the same run.
void BM_FractureUpdate(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = interactive_body(static_cast<int>(state.range(0)), n, Body::beam);
  Solver solver(m, n);
  for (int k = 0; k < 10; ++k) solver.step();
  Fracture fracture(m);
  for (auto _ : state) benchmark::DoNotOptimize(fracture.update(solver));
  state.counters["particles"] = m.particles.size();
  state.counters["groups_cut"] = static_cast<double>(fracture.events().size());
}

/// One fracture event: a group cut across the grain through its particle (cut_group: the links
/// across its plane found and removed, the rod segments across it cut and frozen in the global
/// solver), on the interactive beam. Each iteration cuts a fresh group, the one nearest the beam's
/// axis in every third layer of particles, so no cut meets another's. Its cost is bounded by two
/// rings of groups: it does not grow with the number of particles.
void BM_FractureCut(benchmark::State& state) {
  Numerics n;
  Model m = interactive_body(static_cast<int>(state.range(0)), n, Body::beam);
  Solver solver(m, n);
  solver.step();
  const FractureIndex index(m);
  const double h = n.spacing_m;
  const Eigen::Vector3d lo = m.particles.rest_x.rowwise().minCoeff();
  const Eigen::Vector3d hi = m.particles.rest_x.rowwise().maxCoeff();
  const Eigen::Vector3d axis = 0.5 * (lo + hi);
  const int layers = static_cast<int>(std::lround((hi.x() - lo.x()) / h));
  std::vector<int> nearest(static_cast<std::size_t>(layers + 1), -1);
  std::vector<double> distance(nearest.size(), 1e300);
  for (int g = 0; g < m.groups.size(); ++g) {
    const Eigen::Vector3d x = m.particles.rest_x.col(m.groups.centre[g]);
    const auto layer = static_cast<std::size_t>(std::lround((x.x() - lo.x()) / h));
    const double d = (x - axis).tail<2>().norm();
    if (d < distance[layer]) distance[layer] = d, nearest[layer] = g;
  }
  std::vector<int> cuts;
  for (int layer = 3; layer + 3 <= layers; layer += 3)
    if (nearest[static_cast<std::size_t>(layer)] >= 0)
      cuts.push_back(nearest[static_cast<std::size_t>(layer)]);
  std::size_t next = 0;
  CutCount count;
  for (auto _ : state) {
    const int g = cuts[next++ % cuts.size()];
    const CutCount c = cut_group(solver, index, g, m.particles.rest_x.col(m.groups.centre[g]),
                                 Eigen::Vector3d::UnitX());
    count.members += c.members;
    count.edges += c.edges;
  }
  state.counters["particles"] = m.particles.size();
  state.counters["members_per_cut"] = static_cast<double>(count.members) / state.iterations();
  state.counters["edges_per_cut"] = static_cast<double>(count.edges) / state.iterations();
}

void fracture_cut_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 10000, 100000}) b->Arg(n);
  // Fewer than the smallest beam's cuts (every third of its 50 layers), so every one is fresh.
  b->Iterations(12)->UseRealTime()->Unit(benchmark::kMicrosecond);
}

/// The global solver's static mode: one load step of the beam's own weight from rest, set-up of
/// the preconditioner included (what a static run pays).
void BM_GlobalStatic(benchmark::State& state) {
  set_threads(state);
  Numerics n;
  Model m = lattice_body(static_cast<int>(state.range(0)), n);
  n.method = Numerics::Method::global;
  n.mode = Numerics::Mode::statics;
  n.dt_s = 1;
  n.tolerance = 1e-6;
  m.gravity = Eigen::Vector3d(0, 0, -9.81);
  for (auto _ : state) {
    state.PauseTiming();
    m.particles.x = m.particles.rest_x;
    std::fill(m.particles.q.begin(), m.particles.q.end(), Eigen::Quaterniond::Identity());
    m.rods.edges.q = m.rods.edges.rest_q;
    Solver solver(m, n);
    state.ResumeTiming();
    solver.step();
  }
  state.counters["particles"] = m.particles.size();
}

void global_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 10000, 100000})
    for (int threads : {1, 2}) b->Args({n, threads});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) b->Args({10000, threads});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

/// Shape matching at two beam sections: the 1.25 k-particle beam's groups have fewer members on
/// average (more boundary), which separates the per-group from the per-member cost.
void group_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 10000})
    for (int threads : {1, 2}) b->Args({n, threads});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

/// group_sizes with the batched kernel's two widths.
void batched_group_sizes(benchmark::internal::Benchmark* b) {
  for (int lanes : {4, 8})
    for (int n : {1000, 10000})
      for (int threads : {1, 2}) b->Args({n, threads, lanes});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

/// The plank at 10 k particles, both widths.
void plank_sizes(benchmark::internal::Benchmark* b) {
  for (int lanes : {4, 8})
    for (int threads : {1, 2}) b->Args({10000, threads, lanes});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

void substep_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 10000, 100000})
    for (int threads : {1, 2}) b->Args({n, threads});
  b->UseManualTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_ShapeMatchingGroups)->Apply(group_sizes);
BENCHMARK(BM_ShapeMatchingGroupsBatched)->Apply(batched_group_sizes);
BENCHMARK(BM_ShapeMatchingGroupsBatchedOnlyIteration)->Apply(batched_group_sizes);
BENCHMARK(BM_ShapeMatchingGroupsBatchedPlank)->Apply(plank_sizes);
BENCHMARK(BM_RodSegmentsDirect)->Apply(sizes);
BENCHMARK(BM_RodSegmentsDirectBatched)->Apply(sizes);
BENCHMARK(BM_RodSegmentsGaussSeidel)->Apply(sizes);
BENCHMARK(BM_RodSegmentsGaussSeidelBatched)->Apply(sizes);
BENCHMARK(BM_Substep)->Apply(substep_sizes);
BENCHMARK(BM_Frame)->Apply(sizes);
BENCHMARK(BM_GlobalFrame)->Apply(global_sizes);
// The same 60 frames (two reversals of gravity) at every size: the same motion, so the same work.
BENCHMARK(BM_GlobalFrameRefined)->Apply(global_sizes)->Iterations(60);
BENCHMARK(BM_GroupFailure)->Apply(global_sizes);
BENCHMARK(BM_FractureUpdate)->Apply(global_sizes);
BENCHMARK(BM_FractureCut)->Apply(fracture_cut_sizes);
BENCHMARK(BM_GlobalStatic)->Apply(global_sizes)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
