#include "pbdwood/io/prep.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "pbdwood/io/vtk_writer.hpp"
#include "pbdwood/io/vtu_writer.hpp"
#include "wood/exit_codes.hpp"
#include "wood/staged_directory.hpp"

namespace pbdwood {

namespace {

VtpPolyData particles_poly_data(const Model& model) {
  const Particles& p = model.particles;
  const int n = p.size();
  VtpPolyData d;
  d.points = p.rest_x;
  for (std::int64_t i = 0; i < n; ++i) d.verts.add({&i, 1});
  Eigen::MatrixXd rod = Eigen::MatrixXd::Constant(1, n, -1.0);
  std::vector<std::int64_t> ids;
  for (std::size_t r = 0; r < model.rods.rods.size(); ++r) {
    const Rod& chain = model.rods.rods[r];
    ids.clear();
    for (int k = 0; k < chain.count; ++k) {
      const int i = model.rods.chain[chain.first + k];
      ids.push_back(i);
      rod(0, i) = static_cast<double>(r);
    }
    d.lines.add(ids);
  }
  Eigen::MatrixXd volume(1, n), group_size = Eigen::MatrixXd::Zero(1, n), fibre(3, n);
  for (int i = 0; i < n; ++i) volume(0, i) = p.mass[i] / model.material.density;
  for (int g = 0; g < model.groups.size(); ++g) {
    const int c = model.groups.centre[g];
    group_size(0, c) = model.groups.end(g) - model.groups.begin(g);
    fibre.col(c) = model.groups.rest_frame[g].toRotationMatrix().col(0);
  }
  Eigen::MatrixXd inv_mass(1, n);
  for (int i = 0; i < n; ++i) inv_mass(0, i) = p.inv_mass[i];
  d.point_data.push_back({"volume", volume});
  d.point_data.push_back({"group_size", group_size});
  d.point_data.push_back({"rod", rod});
  d.point_data.push_back({"fibre_direction", fibre});
  d.point_data.push_back({"inverse_mass", inv_mass});
  return d;
}

VtpPolyData groups_poly_data(const Model& model) {
  VtpPolyData d;
  d.points = model.particles.rest_x;
  const ShapeMatchingGroups& G = model.groups;
  for (int g = 0; g < G.size(); ++g) {
    const std::int64_t c = G.centre[g];
    for (int k = G.begin(g); k < G.end(g); ++k)
      if (G.members[k] > c) d.lines.add(std::vector<std::int64_t>{c, G.members[k]});
  }
  return d;
}

}  // namespace

nlohmann::json sampling_json(const SamplingStatistics& s) {
  return {{"particles", s.particles},
          {"rods", s.rods},
          {"particles_on_no_rod", s.unrodded},
          {"mean_particles_per_rod", s.mean_rod_particles},
          {"group_members", {{"min", s.group_min}, {"mean", s.group_mean}, {"max", s.group_max}}},
          {"clipped_cells", s.clipped_cells},
          {"solid_volume_m3", s.solid_volume_m3},
          {"cell_volume_m3", s.cell_volume_m3},
          {"rod_edge_angle_rad", {{"mean", s.mean_edge_angle_rad}, {"max", s.max_edge_angle_rad}}}};
}

nlohmann::json fracture_mesh_json(const FractureMeshStatistics& s) {
  return {{"cells", s.cells},
          {"clipped_cells", s.clipped_cells},
          {"closed_cells", s.closed_cells},
          {"cell_volume_m3", s.cell_volume_m3},
          {"solid_volume_m3", s.solid_volume_m3},
          {"build_time_s", s.build_time_s}};
}

std::vector<VtpArray> fracture_cell_data(const FractureMesh& mesh, const Model& model,
                                         const Fracture* fracture) {
  std::vector<VtpArray> data;
  data.push_back(
      {"volume", Eigen::Map<const Eigen::MatrixXd>(mesh.volume.data(), 1, mesh.cells())});
  for (VtpArray& a : group_state_arrays(model, fracture)) data.push_back(std::move(a));
  return data;
}

int prep_scene(const PrepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  try {
    const wood::Scene scene = wood::load_scene(options.scene);
    const Numerics numerics = resolve_numerics(scene);
    SamplingStatistics stats;
    // A sampled solid's checked surface is written too (surface.stl): a generator's surface can
    // be given to other tools, or back to pbdwood as a mesh file.
    SurfaceMesh surface;
    const Model model = build_scene_model(scene, numerics, &stats, &surface);
    const auto built = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(built - start).count();
    FractureMesh mesh;
    FractureMeshStatistics mesh_stats;
    if (numerics.voronoi_mesh) {
      mesh = scene_fracture_mesh(scene, numerics, model, surface);
      const double mesh_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - built).count();
      mesh_stats = fracture_mesh_statistics(mesh, surface);
      mesh_stats.build_time_s = mesh_seconds;
    }
    wood::StagedDirectory out(options.out);
    write_vtp(out.staging() / "particles.vtp", particles_poly_data(model));
    write_vtp(out.staging() / "groups.vtp", groups_poly_data(model));
    if (needs_sampling(scene)) write_surface_stl(surface, out.staging() / "surface.stl");
    if (numerics.voronoi_mesh)
      write_fracture_vtu(out.staging() / "voronoi.vtu", mesh, mesh.rest_vertices,
                         fracture_cell_data(mesh, model));
    nlohmann::json summary = {{"scene", scene.name},
                              {"scene_file", scene.file.string()},
                              {"builder", needs_sampling(scene) ? "sampled" : "lattice"},
                              {"spacing_m", numerics.spacing_m},
                              {"seed", numerics.seed},
                              {"particles", model.particles.size()},
                              {"rods", model.rods.rods.size()},
                              {"rod_segments", model.rods.stretch_shear.size()},
                              {"groups", model.groups.size()},
                              {"group_members", model.groups.member_count()},
                              {"build_time_s", seconds}};
    if (needs_sampling(scene)) summary["sampling"] = sampling_json(stats);
    if (numerics.voronoi_mesh) summary["voronoi_mesh"] = fracture_mesh_json(mesh_stats);
    {
      std::ofstream s(out.staging() / "summary.json");
      s << summary.dump(2) << "\n";
      if (!s) throw std::runtime_error((options.out / "summary.json").string() + ": cannot write");
    }
    out.commit();
    if (options.progress)
      std::fprintf(stderr, "pbdwood: %s: %d particles, %zu rods, built in %.2f s, output in %s\n",
                   scene.name.c_str(), model.particles.size(), model.rods.rods.size(), seconds,
                   options.out.string().c_str());
    return wood::exit_code::ok;
  } catch (const wood::SceneError& e) {
    std::cerr << "pbdwood: error: " << e.what() << "\n";
    return wood::exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "pbdwood: error: " << e.what() << "\n";
    return wood::exit_code::error;
  }
}

}  // namespace pbdwood
