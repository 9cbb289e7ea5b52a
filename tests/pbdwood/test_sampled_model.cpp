// Models built from irregular samplings (pbdwood/mesh/sampled_model.hpp): the stiffness mapping
// holds under a homogeneous strain, and a cantilever sampled from a surface file deflects as the
// same box built as a lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "mesh_fixtures.hpp"
#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/shape_matching.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/solver.hpp"

using namespace pbdwood;
namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / "pbdwood_sampled_model_test";

/// Writes the box [0, size] as an OBJ surface and returns its path.
fs::path box_obj(const std::string& name, const Eigen::Vector3d& size) {
  fs::create_directories(kDir);
  const fs::path p = kDir / name;
  std::ofstream f(p);
  for (int c = 0; c < 8; ++c)
    f << "v " << (c & 1) * size.x() << " " << ((c >> 1) & 1) * size.y() << " "
      << ((c >> 2) & 1) * size.z() << "\n";
  f << "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\n"
       "f 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
  return p;
}

wood::Scene scene_from(const std::string& geometry, const std::string& rest) {
  const std::string text = R"({"name": "sampled", "geometry": )" + geometry +
                           R"(, "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},)"
                           R"( "material": {"preset": "sitka-spruce"}, )" +
                           rest + "}";
  return wood::parse_scene(text, kDir / "sampled.json");
}

/// Energy density of the groups whose whole neighbourhood lies `depth` inside the box [0, size]
/// under the homogeneous strain eps (world = fibre axes), over the volumes they stand for.
double interior_group_energy_density(Model m, const Eigen::Matrix3d& eps,
                                     const Eigen::Vector3d& size, double depth) {
  Particles& p = m.particles;
  for (int i = 0; i < p.size(); ++i) p.x.col(i) = p.rest_x.col(i) + eps * p.rest_x.col(i);
  double energy = 0, volume = 0;
  for (int g = 0; g < m.groups.size(); ++g) {
    const Eigen::Vector3d c = p.rest_x.col(m.groups.centre[g]);
    if ((c.array() < depth).any() || (c.array() > size.array() - depth).any()) continue;
    m.groups.rotation[g] = Eigen::Quaterniond::Identity();
    energy += shape_matching_energy(m.groups, g, p);
    volume += p.mass[m.groups.centre[g]] / m.material.density;
  }
  return energy / volume;
}

}  // namespace

TEST(SampledModel, HomogeneousStrainGivesTheMappedEnergyDensity) {
  // Irregular groups: each group's stiffness solves the per-axis rule with its own second moments
  // (prep/stiffness_mapping.hpp), so that the interior's energy density under shear in LR and LT
  // and the mean of uniaxial R and T is the split's, as the lattice's is exactly. The rule drops
  // the off-diagonal second moments and the particles' orientation term (the particles stay
  // unturned while a group's polar rotation turns by O(e)), and falls back to the isotropic rule
  // for groups nearly flat: effects that average over many groups, 5 %.
  const Eigen::Vector3d size(0.12, 0.08, 0.08);
  const wood::Scene scene =
      scene_from(R"({"type": "mesh", "file": ")" + box_obj("block.obj", size).string() + R"("})",
                 R"("end_time_s": 1)");
  Numerics n;
  n.spacing_m = 0.01;
  SamplingStatistics stats;
  const Model model = build_sampled_model(scene, n, &stats);
  const Eigen::Vector3d k = model.split.shape_matching_moduli;
  const double e = 1e-6, depth = 0.025;
  auto strain = [&](int a, int b) {
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    s(a, b) = s(b, a) = e;
    return s;
  };
  // psi = 1/2 sum_ab K_ab eps_ab^2: shear a-b (eps_ab = eps_ba = e) (K_ab + K_ba) e^2 / 2.
  const double lr = interior_group_energy_density(model, strain(0, 1), size, depth);
  const double lt = interior_group_energy_density(model, strain(0, 2), size, depth);
  const double rr = interior_group_energy_density(model, strain(1, 1), size, depth);
  const double tt = interior_group_energy_density(model, strain(2, 2), size, depth);
  const double ll = interior_group_energy_density(model, strain(0, 0), size, depth);
  const double rt = interior_group_energy_density(model, strain(1, 2), size, depth);
  std::cout << "  " << stats.particles << " particles, groups of " << stats.group_min << " to "
            << stats.group_max << " (mean " << stats.group_mean << ")\n"
            << "  energy density over the split's: shear LR " << lr / (0.5 * (k[0] + k[1]) * e * e)
            << ", shear LT " << lt / (0.5 * (k[0] + k[2]) * e * e) << ", mean of RR and TT "
            << (rr + tt) / (0.5 * (k[1] + k[2]) * e * e) << "; not matched by the rule: LL "
            << ll / (0.5 * k[0] * e * e) << ", RR " << rr / (0.5 * k[1] * e * e) << ", TT "
            << tt / (0.5 * k[2] * e * e) << ", shear RT " << rt / (0.5 * (k[1] + k[2]) * e * e)
            << "\n";
  EXPECT_NEAR(lr / (0.5 * (k[0] + k[1]) * e * e), 1.0, 0.05);
  EXPECT_NEAR(lt / (0.5 * (k[0] + k[2]) * e * e), 1.0, 0.05);
  EXPECT_NEAR((rr + tt) / (0.5 * (k[1] + k[2]) * e * e), 1.0, 0.05);
}

TEST(SampledModel, RodsCarryTheLongitudinalModulusOverTheWholeVolume) {
  // Uniaxial strain along L: the rods' stretch energy plus the groups' over the whole solid
  // (boundary included) is E_L e^2 / 2 if the rods' sections tile the volume (each particle's
  // volume shared among its segments) and the groups carry k_L: within 5 %, the particles on no
  // rod (whose share of E_L is missing) being few.
  const Eigen::Vector3d size(0.2, 0.05, 0.05);
  const wood::Scene scene =
      scene_from(R"({"type": "mesh", "file": ")" + box_obj("bar.obj", size).string() + R"("})",
                 R"("end_time_s": 1)");
  Numerics n;
  n.spacing_m = 0.01;
  SamplingStatistics stats;
  Model m = build_sampled_model(scene, n, &stats);
  const double e = 1e-6;
  Particles& p = m.particles;
  for (int i = 0; i < p.size(); ++i)
    p.x.col(i) = p.rest_x.col(i) + Eigen::Vector3d(e * p.rest_x(0, i), 0, 0);
  double energy = 0;
  for (int g = 0; g < m.groups.size(); ++g) {
    m.groups.rotation[g] = Eigen::Quaterniond::Identity();
    energy += shape_matching_energy(m.groups, g, p);
  }
  for (const StretchShearConstraint& c : m.rods.stretch_shear)
    energy += stretch_shear_energy(p.x.col(c.p0), p.x.col(c.p1), m.rods.edges.q[c.edge],
                                   c.rest_length, c.compliance);
  const double psi = energy / stats.solid_volume_m3;
  const double E_L = m.material.elastic.E_L;
  std::cout << "  " << stats.particles << " particles, " << stats.unrodded
            << " on no rod: E_L from the energy " << 2 * psi / (e * e) / E_L << " x E_L\n";
  EXPECT_NEAR(2 * psi / (e * e) / E_L, 1.0, 0.05);
  EXPECT_LT(stats.unrodded, 0.02 * stats.particles);
}

namespace {

/// The example cantilever (0.5 x 0.05 x 0.05 m spruce, clamped at x < 0.01 m, 50 N down on
/// x > 0.49 m), solved statically on the global solver; `geometry` is its box or a file of it.
double cantilever_deflection(const std::string& geometry, SamplingStatistics* stats) {
  const wood::Scene scene = scene_from(
      geometry,
      R"("supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [0.01, 1, 1]]}],
         "loads": [{"name": "tip", "type": "force", "box": [[0.49, -1, -1], [2, 1, 1]],
                    "value": [0, 0, -50], "ramp_s": 0.02}],
         "end_time_s": 1, "pbd": {"mode": "static", "dt_s": 1, "spacing_m": 0.01})");
  const Numerics n = resolve_numerics(scene);
  Model m =
      needs_sampling(scene) ? build_sampled_model(scene, n, stats) : build_lattice_model(scene, n);
  Solver solver(m, n);
  while (solver.time() < scene.end_time_s - 0.5 * n.dt_s) solver.step();
  EXPECT_EQ(solver.convergence().unconverged_steps, 0);
  return -solver.handle_state(1).displacement.z();
}

/// The box as an ASCII STL file (write_surface_stl).
fs::path box_stl(const std::string& name, const Eigen::Vector3d& size) {
  fs::create_directories(kDir);
  const fs::path p = kDir / name;
  write_surface_stl(box_surface(size), p);
  return p;
}

}  // namespace

TEST(SampledCantilever, StlBoxDeflectsAsTheLatticeBox) {
  // The same continuum problem on two discretisations of 1 cm: within 5 % of each other. Both
  // are 2 to 3 % from Timoshenko (the lattice stiffer, test_global_solver.cpp); the sampling's
  // outer rods lie at a random depth under the surface where the lattice's lie at half a cell.
  const Eigen::Vector3d size(0.5, 0.05, 0.05);
  SamplingStatistics stats;
  const double sampled = cantilever_deflection(
      R"({"type": "mesh", "file": ")" + box_stl("beam.stl", size).string() + R"("})", &stats);
  const double lattice =
      cantilever_deflection(R"({"type": "box", "size": [0.5, 0.05, 0.05]})", nullptr);
  std::cout << "  sampled from STL (" << stats.particles << " particles, " << stats.rods
            << " rods): " << sampled << " m; lattice: " << lattice << " m; ratio "
            << sampled / lattice << "\n";
  EXPECT_NEAR(sampled / lattice, 1.0, 0.05);
}

TEST(SampledCantilever, GeneratedBeamAndItsStlGiveTheSameSamplingAndDeflection) {
  // A tapered round beam from the skeleton generator (gmsh), and the same surface exported as an
  // STL (write_surface_stl, as `pbdwood prep` writes surface.stl) and read back as a mesh file: the
  // points come back to the last bit, so the sampling is the same particle for particle and the
  // deflection the same to rounding (the issue asks for 5 %; 1e-9 holds).
  const std::string generator =
      R"({"type": "skeleton", "mesh_size_m": 0.005,
          "segments": [{"from": [0, 0.025, 0.025], "to": [0.5, 0.025, 0.025],
                        "radius": [0.027, 0.023]}]})";
  SamplingStatistics generated, exported;
  const double a = cantilever_deflection(generator, &generated);
  fs::create_directories(kDir);
  const fs::path stl = kDir / "round-beam.stl";
  write_surface_stl(scene_surface(scene_from(generator, R"("supports": [], "loads": [],
                                                            "end_time_s": 1)")),
                    stl);
  const double b =
      cantilever_deflection(R"({"type": "mesh", "file": ")" + stl.string() + R"("})", &exported);
  std::cout << "  generated round beam: " << generated.particles << " particles, " << generated.rods
            << " rods, deflection " << a << " m; from its STL: " << exported.particles
            << " particles, " << exported.rods << " rods, " << b << " m\n";
  EXPECT_EQ(generated.particles, exported.particles);
  EXPECT_EQ(generated.rods, exported.rods);
  EXPECT_EQ(generated.unrodded, exported.unrodded);
  EXPECT_EQ(generated.group_min, exported.group_min);
  EXPECT_EQ(generated.group_max, exported.group_max);
  EXPECT_EQ(generated.clipped_cells, exported.clipped_cells);
  EXPECT_NEAR(generated.group_mean, exported.group_mean, 1e-12);
  EXPECT_NEAR(exported.solid_volume_m3 / generated.solid_volume_m3, 1.0, 1e-12);
  EXPECT_NEAR(exported.cell_volume_m3 / generated.cell_volume_m3, 1.0, 1e-12);
  EXPECT_NEAR(exported.mean_edge_angle_rad, generated.mean_edge_angle_rad, 1e-12);
  EXPECT_NEAR(b / a, 1.0, 1e-9);
}

TEST(SampledCantilever, RegionsByPhysicalSurfaceHoldTheParticlesTheFacesBound) {
  // The example cantilever as a gmsh surface with physical surfaces "root" (x = 0), "tip"
  // (x = 0.5) and "sides". Clamped and loaded by group, it takes the particles whose Voronoi
  // cells the end faces bound (the layer next to each face; fill and grow keeps particles at
  // least a tenth of a spacing inside). The deflection matches the same beam clamped and loaded
  // through 1 cm boxes within 5 %: the clamp holds the particles within 1 cm of the root in one
  // case and the first layer in the other, a difference of rotation at the root of order h / L.
  const Eigen::Vector3d size(0.5, 0.05, 0.05);
  const SurfaceMesh box = test::box_surface(size);
  std::vector<int> group(box.triangles.cols(), 2);
  for (Eigen::Index t = 0; t < box.triangles.cols(); ++t) {
    const double x0 = box.vertices(0, box.triangles(0, t));
    bool flat = true;
    for (int k = 1; k < 3; ++k) flat = flat && box.vertices(0, box.triangles(k, t)) == x0;
    if (flat) group[t] = x0 == 0 ? 0 : 1;
  }
  fs::create_directories(kDir);
  const fs::path msh = kDir / "beam-groups.msh";
  test::write_msh_with_groups(msh, box, group, {"root", "tip", "sides"});
  const std::string geometry = R"({"type": "mesh", "file": ")" + msh.string() + R"("})";
  const wood::Scene scene = scene_from(
      geometry, R"("supports": [{"name": "root", "type": "clamp", "physical_group": "root"}],
                   "loads": [{"name": "tip", "type": "force", "physical_group": "tip",
                              "value": [0, 0, -50], "ramp_s": 0.02}],
                   "end_time_s": 1, "pbd": {"mode": "static", "dt_s": 1, "spacing_m": 0.01})");
  const Numerics n = resolve_numerics(scene);
  Model m = build_sampled_model(scene, n);
  const double h = n.spacing_m;
  for (int k = 0; k < 2; ++k) {
    const std::vector<int>& sel = m.handles[k].particles;
    const double face = k == 0 ? 0.0 : size.x();
    ASSERT_GT(sel.size(), 10u);
    // Every chosen particle is near its face; every particle very near the face is chosen.
    for (int i : sel) EXPECT_LT(std::abs(m.particles.rest_x(0, i) - face), 1.5 * h) << i;
    for (int i = 0; i < m.particles.size(); ++i) {
      if (std::abs(m.particles.rest_x(0, i) - face) < 0.3 * h) {
        EXPECT_TRUE(std::binary_search(sel.begin(), sel.end(), i)) << i;
      }
    }
  }
  Solver solver(m, n);
  while (solver.time() < scene.end_time_s - 0.5 * n.dt_s) solver.step();
  EXPECT_EQ(solver.convergence().unconverged_steps, 0);
  const double by_group = -solver.handle_state(1).displacement.z();
  const double by_box = cantilever_deflection(geometry, nullptr);
  std::cout << "  clamped and loaded by physical surface: " << by_group
            << " m; by 1 cm boxes: " << by_box << " m; ratio " << by_group / by_box << "\n";
  EXPECT_NEAR(by_group / by_box, 1.0, 0.05);

  const wood::Scene unknown = scene_from(
      geometry, R"("supports": [{"name": "root", "type": "clamp", "physical_group": "base"}],
                   "loads": [], "end_time_s": 1, "pbd": {"spacing_m": 0.01})");
  try {
    build_sampled_model(unknown, resolve_numerics(unknown));
    ADD_FAILURE() << "an unknown group was accepted";
  } catch (const wood::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("supports[0].physical_group: the surface has no physical "
                                         "surface \"base\" (it has: root, sides, tip)"),
              std::string::npos)
        << e.what();
  }
}

TEST(SampledCantilever, SkeletonEndsAreRegionsByName) {
  // The tapered round beam of the generator clamped on its free end "seg0_from" and loaded on
  // "seg0_to" (the names fem_reference's generated mesh has): the layer of particles next to
  // each end, deflecting as the same beam through 1 cm boxes within 5 % (the clamps differ by
  // the rotation of a 1 cm slab, of order h / L).
  const std::string geometry =
      R"({"type": "skeleton", "mesh_size_m": 0.005,
          "segments": [{"from": [0, 0.025, 0.025], "to": [0.5, 0.025, 0.025],
                        "radius": [0.027, 0.023]}]})";
  const wood::Scene scene = scene_from(
      geometry, R"("supports": [{"name": "root", "type": "clamp", "physical_group": "seg0_from"}],
                   "loads": [{"name": "tip", "type": "force", "physical_group": "seg0_to",
                              "value": [0, 0, -50], "ramp_s": 0.02}],
                   "end_time_s": 1, "pbd": {"mode": "static", "dt_s": 1, "spacing_m": 0.01})");
  const Numerics n = resolve_numerics(scene);
  Model m = build_sampled_model(scene, n);
  for (int k = 0; k < 2; ++k) {
    ASSERT_GT(m.handles[k].particles.size(), 5u);
    for (int i : m.handles[k].particles)
      EXPECT_LT(std::abs(m.particles.rest_x(0, i) - 0.5 * k), 1.5 * n.spacing_m) << i;
  }
  Solver solver(m, n);
  while (solver.time() < scene.end_time_s - 0.5 * n.dt_s) solver.step();
  EXPECT_EQ(solver.convergence().unconverged_steps, 0);
  const double by_name = -solver.handle_state(1).displacement.z();
  const double by_box = cantilever_deflection(geometry, nullptr);
  std::cout << "  skeleton beam by end names: " << by_name << " m; by 1 cm boxes: " << by_box
            << " m; ratio " << by_name / by_box << "\n";
  EXPECT_NEAR(by_name / by_box, 1.0, 0.05);
}
