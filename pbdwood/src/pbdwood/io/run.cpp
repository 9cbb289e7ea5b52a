#include "pbdwood/io/run.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "pbdwood/io/hdf5_series.hpp"
#include "pbdwood/io/prep.hpp"
#include "pbdwood/io/vtk_writer.hpp"
#include "pbdwood/io/vtu_writer.hpp"
#include "pbdwood/solver/crack_surface.hpp"
#include "pbdwood/solver/fracture.hpp"
#include "pbdwood/solver/group_failure.hpp"
#include "pbdwood/solver/skinning.hpp"
#include "pbdwood/solver/solver.hpp"
#include "wood/exit_codes.hpp"
#include "wood/material_json.hpp"
#include "wood/staged_directory.hpp"

namespace pbdwood {

namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json handle_json(const Handle& hd, const HandleState& s, double peak) {
  return {{"name", hd.name},
          {"displacement_m", vec(s.displacement)},
          {"reaction_force_N", vec(s.reaction)},
          {"peak_force_N", peak}};
}

}  // namespace

int run_scene(const RunOptions& options) {
  const auto wall_start = Clock::now();
  try {
    const wood::Scene scene = wood::load_scene(options.scene);
    const Numerics numerics = resolve_numerics(scene);
    SamplingStatistics sampling;
    SurfaceMesh surface;
    Model model = build_scene_model(scene, numerics, &sampling, &surface);
    FractureMesh mesh;
    FractureMeshStatistics mesh_stats;
    if (numerics.voronoi_mesh) {
      const auto mesh_start = Clock::now();
      mesh = scene_fracture_mesh(scene, numerics, model, surface);
      mesh_stats = fracture_mesh_statistics(mesh, surface);
      mesh_stats.build_time_s = std::chrono::duration<double>(Clock::now() - mesh_start).count();
    }
    wood::StagedDirectory out(options.out);
    Solver solver(model, numerics);
    std::optional<Fracture> fracture;
    if (numerics.fracture) fracture.emplace(model);

    const long frames = std::lround(scene.end_time_s / numerics.dt_s);
    const long vtk_every = std::max(1L, frames / std::max(1, options.vtk_frames));
    std::vector<std::string> names;
    for (const Handle& hd : model.handles) names.push_back(hd.name);
    Hdf5Series series(names);
    PvdSeries pvd, voronoi_pvd, surface_pvd;
    // With fracture, the mesh's open surface: the solid's and the cracks' faces.
    std::optional<CrackSurface> crack_surface;
    if (numerics.voronoi_mesh && fracture) crack_surface.emplace(mesh, model);
    Eigen::Matrix3Xd skinned;
    std::vector<double> peak(model.handles.size(), 0.0);
    std::vector<Eigen::Vector3d> disp(model.handles.size()), react(model.handles.size());

    auto record = [&]() {
      const Energies e = solver.energies();
      for (std::size_t k = 0; k < model.handles.size(); ++k) {
        const HandleState s = solver.handle_state(static_cast<int>(k));
        disp[k] = s.displacement;
        react[k] = s.reaction;
        peak[k] = std::max(peak[k], s.reaction.norm());
      }
      series.add(solver.time(), e.kinetic, e.elastic, e.external_work, disp, react);
    };
    auto write_frame = [&]() {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06ld.vtp", solver.frame());
      const Fracture* broken = fracture ? &*fracture : nullptr;
      write_vtp(out.staging() / name, model, broken);
      pvd.add(solver.time(), name);
      if (numerics.voronoi_mesh) {
        std::snprintf(name, sizeof name, "voronoi_%06ld.vtu", solver.frame());
        skin_fracture_mesh(mesh, model, skinned);
        write_fracture_vtu(out.staging() / name, mesh, skinned,
                           fracture_cell_data(mesh, model, broken));
        voronoi_pvd.add(solver.time(), name);
        if (crack_surface) {
          std::snprintf(name, sizeof name, "surface_%06ld.vtu", solver.frame());
          write_surface_vtu(out.staging() / name, mesh, skinned, crack_surface->faces(mesh, model));
          surface_pvd.add(solver.time(), name);
        }
      }
    };

    record();
    write_frame();
    auto last_report = Clock::now();
    for (long f = 0; f < frames; ++f) {
      if (fracture)
        fracture->step(solver);
      else
        solver.step();
      record();
      if (solver.frame() % vtk_every == 0 || f + 1 == frames) write_frame();
      if (options.progress && Clock::now() - last_report > std::chrono::seconds(2)) {
        last_report = Clock::now();
        const double wall = std::chrono::duration<double>(last_report - wall_start).count();
        const double frac = static_cast<double>(f + 1) / frames;
        std::fprintf(stderr, "pbdwood: t = %.4f / %.4f s (%.0f%%), %.0f s elapsed, ~%.0f s left\n",
                     solver.time(), scene.end_time_s, 100 * frac, wall, wall * (1 - frac) / frac);
      }
    }
    const ConvergenceLog& conv = solver.convergence();
    if (numerics.global())
      series.set_convergence(conv.newton_iterations, conv.krylov_iterations,
                             conv.relative_residual);
    pvd.write(out.staging() / "series.pvd");
    if (numerics.voronoi_mesh) voronoi_pvd.write(out.staging() / "voronoi.pvd");
    if (crack_surface) surface_pvd.write(out.staging() / "surface.pvd");
    series.write(out.staging() / "series.h5");

    double max_disp = 0;
    for (int i = 0; i < model.particles.size(); ++i)
      max_disp =
          std::max(max_disp, (model.particles.x.col(i) - model.particles.rest_x.col(i)).norm());
    const Energies e = solver.energies();
    nlohmann::json loads = nlohmann::json::array(), supports = nlohmann::json::array();
    for (std::size_t k = 0; k < model.handles.size(); ++k) {
      const Handle& hd = model.handles[k];
      (hd.support() ? supports : loads)
          .push_back(handle_json(hd, solver.handle_state(static_cast<int>(k)), peak[k]));
    }
    const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
    nlohmann::json summary = {{"method", "pbd"},
                              {"scene", scene.name},
                              {"scene_file", scene.file.string()},
                              {"material", wood::material_json(scene.material)},
                              {"wall_time_s", wall},
                              {"threads", omp_get_max_threads()},
                              {"steps", solver.frame()},
                              {"end_time_s", solver.time()},
                              {"particles", model.particles.size()},
                              {"rods", model.rods.rods.size()},
                              {"rod_segments", model.rods.stretch_shear.size()},
                              {"groups", model.groups.size()},
                              {"group_members", model.groups.member_count()},
                              {"max_displacement_m", max_disp},
                              {"at_rest", solver.at_rest()},
                              {"kinetic_energy_J", e.kinetic},
                              {"elastic_energy_J", e.elastic},
                              {"external_work_J", e.external_work},
                              {"numerics",
                               {{"preset", numerics.preset},
                                {"solver", numerics.method_name()},
                                {"mode", numerics.mode_name()},
                                {"spacing_m", numerics.spacing_m},
                                {"dt_s", numerics.dt_s},
                                {"substeps", numerics.substeps},
                                {"iterations", numerics.iterations},
                                {"damping_per_s", numerics.damping_per_s},
                                {"rest_tolerance", numerics.rest_tolerance},
                                {"tolerance", numerics.tolerance},
                                {"fracture", numerics.fracture}}},
                              {"loads", loads},
                              {"supports", supports}};
    if (needs_sampling(scene)) summary["sampling"] = sampling_json(sampling);
    if (numerics.voronoi_mesh) summary["voronoi_mesh"] = fracture_mesh_json(mesh_stats);
    if (fracture) {
      const std::vector<FractureEvent>& events = fracture->events();
      summary["fractured"] = !events.empty();
      summary["fragments"] = count_fragments(model);
      summary["first_fracture_time_s"] =
          events.empty() ? nlohmann::json(nullptr) : nlohmann::json(events.front().time_s);
      summary["groups_cut"] = events.size();
      summary["dissipated_energy_J"] = fracture->dissipated_energy();
    }
    {
      // How close the final state is to breaking: each mode's largest index over the groups.
      GroupFailure failure;
      evaluate_group_failure(model, failure);
      nlohmann::json worst;
      for (int m = 0; m < kFailureModes; ++m)
        worst[kFailureModeNames[m]] =
            failure.index.cols() > 0 ? failure.index.row(m).maxCoeff() : 0.0;
      summary["max_failure_index"] = worst;
    }
    if (numerics.global()) {
      // Mean and worst per step, and the steps that stopped short of the tolerance.
      const double steps = std::max<double>(1, static_cast<double>(conv.steps));
      long newton = 0, krylov = 0;
      for (int k : conv.newton_iterations) newton += k;
      for (int k : conv.krylov_iterations) krylov += k;
      summary["convergence"] = {
          {"steps", conv.steps},
          {"newton_iterations_per_step", newton / steps},
          {"krylov_iterations_per_step", krylov / steps},
          {"krylov_iterations_per_newton", newton > 0 ? static_cast<double>(krylov) / newton : 0.0},
          {"worst_newton_iterations", conv.worst_newton},
          {"worst_krylov_iterations", conv.worst_krylov},
          {"worst_relative_residual", conv.worst_residual},
          {"unconverged_steps", conv.unconverged_steps},
          {"preconditioner_setups", conv.preconditioner_setups}};
    }
    {
      std::ofstream s(out.staging() / "summary.json");
      s << summary.dump(2) << "\n";
      if (!s) throw std::runtime_error((options.out / "summary.json").string() + ": cannot write");
    }
    out.commit();
    if (numerics.global() && conv.unconverged_steps > 0)
      std::fprintf(stderr,
                   "pbdwood: warning: %ld of %ld steps stopped short of the tolerance %.1e "
                   "(worst relative residual %.2e); summary.json \"convergence\" has the figures\n",
                   conv.unconverged_steps, conv.steps, numerics.tolerance, conv.worst_residual);
    if (options.progress)
      std::fprintf(stderr, "pbdwood: %s done in %.1f s, %ld steps, at rest: %s, output in %s\n",
                   scene.name.c_str(), wall, solver.frame(), solver.at_rest() ? "yes" : "no",
                   options.out.string().c_str());
    return wood::exit_code::ok;
  } catch (const wood::SceneError& e) {
    std::cerr << "pbdwood: error: " << e.what() << "\n";
    return wood::exit_code::bad_input;
  } catch (const BlowUpError& e) {
    std::cerr << "pbdwood: error: " << options.scene.string() << ": " << e.what() << "\n";
    return wood::exit_code::numerical_failure;
  } catch (const std::exception& e) {
    std::cerr << "pbdwood: error: " << e.what() << "\n";
    return wood::exit_code::error;
  }
}

}  // namespace pbdwood
