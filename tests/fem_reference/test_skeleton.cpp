// fem_reference on the tetrahedral mesh it generates for a skeleton (wood/skeleton_solid.hpp,
// fem_reference/skeleton_mesh.hpp), P2 tetrahedra.
//
// SkeletonMesh.*: the physical groups of the generated mesh, its determinism, separate solids
// refused.
//
// SkeletonCantilever.*: a one-segment straight cylinder (radius r = 10 mm, length L = 0.4 m,
// L / D = 20), grain along the skeleton (L axial, R radial, T tangential), clamped on its free
// end "seg0_from" (every DoF of the face), loaded by a uniform traction of total F along y on
// "seg0_to". Reference: Timoshenko's cantilever, w = F L^3 / (3 E_L I) + F L / (kappa G A)
// (wood/beam_theory.hpp), compared with the area mean of u_y over the loaded face (the
// displacement work-conjugate to a uniform traction).
//  - The material is the spruce of fem_test::spruce() made transversely isotropic about L
//    (E_T = E_R, G_LT = G_LR, nu_LT = nu_LR): with the grain cylindrical about the axis, the
//    section's stiffness is then the same in every direction, so G = G_LR is the shear modulus
//    of the bending plane whatever the direction of the load, and E_L I the bending stiffness.
//  - The mesh's bark is a polyhedron inscribed in the cylinder, whose section is smaller than the
//    circle by O((h / r)^2) (h the edge); I and A of the beam theory are therefore those of the
//    meshed body (its volume integrals of 1 and of the squared distance from the bending axis,
//    divided by L), so that the comparison measures the FE and not the faceting; the faceting
//    itself is reported and vanishes under refinement (SkeletonCantileverSweep).
//  - Tolerance 1 %. The terms beam theory neglects: the shear term itself is 0.85 % of w
//    (3 E_L r^2 / (4 kappa G_LR L^2), E_L / G_LR = 15.6, (r / L)^2 = 1 / 1600), and Cowper's kappa
//    for a circle spans 6/7 (nu = 0) to 0.9 (nu = 0.5), i.e. 5 % of the shear term, 0.04 % of w;
//    the clamp (warping and Poisson contraction suppressed on the root face) and the uniform end
//    traction stiffen by ~0.2 % (the rectangular cantilever's end effect, test_cantilever.cpp, 0.15
//    % at L / h = 10); beam theory with the mean section of a mesh whose section varies slightly
//    along its length (the compliance is int (L - z)^2 / (E I(z)) dz, not L^3 / (3 E mean I)):
//    second order in the relative fluctuation of I. Together under 0.5 %; the P2 discretisation
//    error on the cantilever of tetrahedra is 0.2 % (test_cantilever.cpp). Measured: -0.08 % at
//    3 edges per radius (-0.12 % at 2), while the faceting alone takes 2.6 % (5.8 %) off the
//    circle's I.
#include <deal.II/base/mpi.h>
#include <deal.II/grid/tria.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include "fem_reference/mesh_from_scene.hpp"
#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/problem_settings.hpp"
#include "fem_reference/skeleton_mesh.hpp"
#include "fem_test_scenes.hpp"
#include "wood/beam_theory.hpp"

using namespace fem_reference;
namespace fs = std::filesystem;

namespace {

constexpr double k_radius = 0.01, k_length = 0.4, k_force = 5.0;

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

wood::Material transversely_isotropic_spruce() {
  wood::Material m = fem_test::spruce();
  m.elastic.E_T = m.elastic.E_R;
  m.elastic.G_LT = m.elastic.G_LR;
  m.elastic.nu_LT = m.elastic.nu_LR;
  return m;
}

wood::Scene cylinder_scene() {
  wood::Scene s;
  s.name = "skeleton-cylinder";
  s.file = "skeleton-cylinder (built in code)";
  s.geometry.type = wood::Geometry::Type::skeleton;
  s.geometry.skeleton = {{{0, 0, 0}, {0, 0, k_length}, k_radius, k_radius}};
  s.fibers.type = wood::FiberField::Type::skeleton;
  s.fibers.skeleton = s.geometry.skeleton;
  s.material = transversely_isotropic_spruce();
  wood::Support clamp;
  clamp.name = "root";
  clamp.type = wood::Support::Type::clamp;
  clamp.physical_group = "seg0_from";
  s.supports = {clamp};
  wood::Load tip;
  tip.name = "tip";
  tip.type = wood::Load::Type::force;
  tip.physical_group = "seg0_to";
  tip.value = Eigen::Vector3d(0, k_force, 0);
  s.loads = {tip};
  return s;
}

fs::path mesh_dir() {
  const fs::path d = fs::path(PBDWOOD_FEM_SKELETON_DIR);
  fs::create_directories(d);
  return d;
}

/// Volume V and second moment I_x = int y^2 dV - (int y dV)^2 / V of the tetrahedra of `msh`
/// about the centroidal axis parallel to x. Per tetrahedron of volume V_e and vertex
/// coordinates y_i: int y dV = V_e / 4 sum y_i, int y^2 dV = V_e / 20 (sum y_i^2 + (sum y_i)^2)
/// (exact for a linear tetrahedron; Tonon 2004, "Explicit exact formulas for the 3-D tetrahedron
/// inertia tensor in terms of its vertex coordinates", J. Math. Stat. 1, eq. 2).
struct MeshSection {
  double area = 0, second_moment = 0;  ///< V / L and I_x / L
};
MeshSection mesh_section(const fs::path& msh) {
  dealii::Triangulation<3> tria;
  read_gmsh_mesh(tria, msh, "skeleton-cylinder");
  double V = 0, Sy = 0, Syy = 0;
  for (const auto& cell : tria.active_cell_iterators()) {
    const auto a = cell->vertex(0), b = cell->vertex(1), c = cell->vertex(2), d = cell->vertex(3);
    const double Ve = std::abs((b - a) * dealii::cross_product_3d(c - a, d - a)) / 6;
    double s = 0, s2 = 0;
    for (unsigned int v = 0; v < 4; ++v) {
      s += cell->vertex(v)[1];
      s2 += cell->vertex(v)[1] * cell->vertex(v)[1];
    }
    V += Ve;
    Sy += Ve * s / 4;
    Syy += Ve * (s2 + s * s) / 20;
  }
  return {V / k_length, (Syy - Sy * Sy / V) / k_length};
}

struct TipResult {
  double deflection = 0;   ///< area mean of u_y over seg0_to [m]
  double beam_theory = 0;  ///< Timoshenko with the meshed body's section [m]
  double faceting = 0;     ///< I of the meshed body / I of the circle - 1
  RunResult run;
};

TipResult solve_cylinder(double edges_per_radius) {
  const wood::Scene scene = cylinder_scene();
  ProblemSettings s = settings_from_scene(scene);
  s.skeleton_edge_m = k_radius / edges_per_radius;
  s.load_steps = 1;
  s.damage = false;
  const fs::path msh = mesh_dir() / ("cylinder_" + std::to_string(edges_per_radius) + ".msh");
  const wood::Scene meshed =
      scene_with_skeleton_mesh(scene, s.skeleton_edge_m, msh, MPI_COMM_WORLD);
  OrthotropicProblem<3> problem(meshed, s, MPI_COMM_WORLD);
  TipResult r;
  r.run = problem.run();
  r.deflection = r.run.handle("tip").displacement_m.back()[1];
  const MeshSection m = mesh_section(msh);
  const auto& e = scene.material.elastic;
  r.beam_theory = wood::timoshenko_tip_deflection(k_force, k_length, e.E_L, e.G_LR, m.second_moment,
                                                  m.area, wood::kCircleShearFactor);
  r.faceting = m.second_moment / wood::CircularSection{k_radius}.second_moment() - 1;
  return r;
}

void print(const char* label, double edges_per_radius, const TipResult& r) {
  if (!root()) return;
  std::cout << "  " << label << " edge r/" << edges_per_radius << ": " << r.run.cells
            << " tetrahedra, " << r.run.dofs << " DoFs, tip " << std::setprecision(7)
            << r.deflection << " m, Timoshenko on the meshed section " << r.beam_theory
            << " m, error " << std::showpos << std::setprecision(3)
            << 100 * (r.deflection / r.beam_theory - 1) << " %, section I vs circle "
            << 100 * r.faceting << std::noshowpos << " %, " << std::setprecision(3)
            << r.run.wall_time_s << " s\n";
}

}  // namespace

TEST(SkeletonMesh, HasTheFreeEndsBarkAndWoodAsPhysicalGroups) {
  // A fork: segment 0 from the root to the joint, segments 1 and 2 from the joint to two tips.
  // The joint is no free end; the three others are.
  wood::Scene s = cylinder_scene();
  s.geometry.skeleton = {{{0, 0, 0}, {0, 0, 0.1}, 0.02, 0.015},
                         {{0, 0, 0.1}, {0.05, 0, 0.2}, 0.012, 0.01},
                         {{0, 0, 0.1}, {-0.05, 0, 0.2}, 0.012, 0.01}};
  const fs::path msh = mesh_dir() / "fork.msh";
  scene_with_skeleton_mesh(s, 0.008, msh, MPI_COMM_WORLD);
  const auto groups = read_physical_names(msh, s.file.string());
  std::vector<std::string> names;
  for (const auto& [name, g] : groups) names.push_back(name + "/" + std::to_string(g.dim));
  EXPECT_EQ(names, (std::vector<std::string>{"bark/2", "seg0_from/2", "seg1_to/2", "seg2_to/2",
                                             "wood/3"}));
  // Same segments, same file: the mesh is deterministic.
  const fs::path again = mesh_dir() / "fork_again.msh";
  scene_with_skeleton_mesh(s, 0.008, again, MPI_COMM_WORLD);
  std::ifstream a(msh), b(again);
  const std::string ta((std::istreambuf_iterator<char>(a)), {}),
      tb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(ta, tb);
}

TEST(SkeletonMesh, SeparateSegmentsAreASceneError) {
  wood::Scene s = cylinder_scene();
  s.geometry.skeleton = {{{0, 0, 0}, {0, 0, 0.1}, 0.01, 0.01},
                         {{0.5, 0, 0}, {0.5, 0, 0.1}, 0.01, 0.01}};
  try {
    scene_with_skeleton_mesh(s, 0.005, mesh_dir() / "apart.msh", MPI_COMM_WORLD);
    ADD_FAILURE() << "two separate cylinders were meshed";
  } catch (const wood::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("2 separate solids"), std::string::npos) << e.what();
  }
}

// Stated mesh: 3 edges per radius (the default of fem.cells_per_m for a skeleton).
TEST(SkeletonCantilever, WithinOnePercentOfTimoshenkoOnTheMeshedSection) {
  const TipResult r = solve_cylinder(k_skeleton_cells_per_radius);
  print("cylinder", k_skeleton_cells_per_radius, r);
  EXPECT_LT(std::abs(r.deflection / r.beam_theory - 1), 0.01);
}

// Refinement: 1, 2, 3 and 4 edges per radius. The FE tip converges, and so does the faceted
// geometry: the section's I tends to the circle's (at the rate 2 of an inscribed polygon,
// I deficit ~ (h / r)^2 / 3 for chords h), and with it the tip to Timoshenko for the circle.
TEST(SkeletonCantileverSweep, TipConvergesToTimoshenkoForTheCircle) {
  const auto& e = transversely_isotropic_spruce().elastic;
  const wood::CircularSection circle{k_radius};
  const double reference =
      wood::timoshenko_tip_deflection(k_force, k_length, e.E_L, e.G_LR, circle.second_moment(),
                                      circle.area(), wood::kCircleShearFactor);
  std::vector<double> edges{1, 2, 3, 4}, tip, error;
  for (const double n : edges) {
    const TipResult r = solve_cylinder(n);
    print("sweep", n, r);
    tip.push_back(r.deflection);
    error.push_back(r.deflection / reference - 1);
    // At every resolution the FE agrees with beam theory on its own meshed section.
    EXPECT_LT(std::abs(r.deflection / r.beam_theory - 1), 0.01);
  }
  if (root()) {
    std::cout << "  Timoshenko for the circle: " << std::setprecision(7) << reference << " m\n";
    for (std::size_t i = 0; i < edges.size(); ++i)
      std::cout << "    r/" << edges[i] << ": tip vs circle " << std::showpos
                << std::setprecision(3) << 100 * error[i] << std::noshowpos << " %\n";
  }
  // The faceted section is smaller than the circle, so the meshed body is softer than the
  // circle's beam; the excess falls under refinement, and the tip extrapolated from the two
  // finest meshes at the faceting's rate 2 (Richardson: u + (u - u_coarse) / ((n / n_coarse)^2
  // - 1)) is Timoshenko's for the circle within the 1 % of the stated-mesh test.
  for (std::size_t i = 1; i < edges.size(); ++i)
    EXPECT_LT(std::abs(error[i]), std::abs(error[i - 1]));
  const std::size_t k = edges.size() - 1;
  const double extrapolated =
      tip[k] + (tip[k] - tip[k - 1]) / (std::pow(edges[k] / edges[k - 1], 2) - 1);
  if (root())
    std::cout << "  extrapolated tip " << std::setprecision(7) << extrapolated << " m, "
              << std::showpos << std::setprecision(3) << 100 * (extrapolated / reference - 1)
              << std::noshowpos << " % from Timoshenko for the circle\n";
  EXPECT_LT(std::abs(extrapolated / reference - 1), 0.01);
}
