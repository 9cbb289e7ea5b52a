// ASTM D143 static bending of a small clear specimen (experiments/astm-d143-bending-*.json)
// against the Wood Handbook's modulus of rupture and modulus of elasticity
// (experiments/astm-d143-handbook.csv, FPL-GTR-190 Table 5-3b).
//
// The specimen is 2 x 2 x 30 in (50.8 x 50.8 x 762 mm) on a span L = 28 in (711.2 mm), loaded at
// mid-span through a block (ASTM D143-14, static bending). The FE model is a slice b = 10 mm
// thick (free faces, generalised plane stress), Q2 cells of 8.47 mm (6 through the depth h, so
// that the support lines at 25.4 mm from the ends are node lines); the head prescribes the
// displacement of a 25.4 mm patch of the top face, with the cells under it and around the
// supports kept elastic (fem.elastic_regions, the steel blocks). The figures follow the
// standard's formulas for centre loading (ASTM D143 static bending; the beam formulas of Wood
// Handbook FPL-GTR-190 ch. 5):
//   MOR = 3 P_max L / (2 b h^2),   MOE = P L^3 / (4 b h^3 delta)  on the initial linear part,
// delta the mid-span deflection of the bottom face (the "deflection" probe of the scene, a force
// load of zero). The failure sequence asserted is the one of clear wood in bending: the fibres
// crush on the compressed side first (plastic strain along L), the tension side breaks later
// (fibre-tension damage).
//
// Tolerances: MOR within 15 % and MOE within 5 % of the table. The handbook means carry a
// between-tree coefficient of variation of 16 % (MOR) and 22 % (MOE) (FPL-GTR-190 Table 5-6), the
// model takes E_L = 1.1 x the bending MOE (species_presets.cpp), and the strengths it combines
// (f_c0, f_t0) are means of other tests; 15 % is one coefficient of variation of MOR, and 5 %
// holds the stiffness to the one conversion the preset makes.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/problem_settings.hpp"
#include "wood/scene.hpp"

using namespace fem_reference;

namespace {

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

struct Handbook {
  double MOR = 0, MOE = 0;
};

Handbook handbook_row(const std::string& scene) {
  std::ifstream in(PBDWOOD_EXPERIMENTS_DIR "/astm-d143-handbook.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream row(line);
    std::string name, preset, mor, moe;
    std::getline(row, name, ',');
    std::getline(row, preset, ',');
    std::getline(row, mor, ',');
    std::getline(row, moe, ',');
    if (name == scene) return {std::stod(mor), std::stod(moe)};
  }
  ADD_FAILURE() << "no row for " << scene << " in astm-d143-handbook.csv";
  return {};
}

void check_bending(const std::string& scene_name) {
  const Handbook table = handbook_row(scene_name);
  const wood::Scene scene = wood::load_scene(PBDWOOD_EXPERIMENTS_DIR "/" + scene_name);
  ProblemSettings s = settings_from_scene(scene);
  s.progress = true;
  OrthotropicProblem<3> problem(scene, s, MPI_COMM_WORLD);
  const RunResult r = problem.run();
  const double b = scene.geometry.size.y(), h = scene.geometry.size.z();
  const double L = 0.7112;  // 28 in, the supports' x distance in the scene
  const HandleHistory& head = r.handle("head");
  const HandleHistory& probe = r.handle("deflection");
  double P_max = 0;
  std::size_t k_peak = 0;
  for (std::size_t k = 0; k < head.reaction_force_N.size(); ++k) {
    const double P = -head.reaction_force_N[k].z();  // the head pushes down on the beam
    if (P > P_max) {
      P_max = P;
      k_peak = k;
    }
  }
  const double MOR = 3 * P_max * L / (2 * b * h * h);
  // Initial slope: the first load step, on the linear branch (no point yielded or damaged yet).
  ASSERT_GT(r.steps.size(), 2u);
  ASSERT_EQ(r.steps[1].max_crushing_strain[0], 0.0) << "the first step must be elastic";
  const double P1 = -head.reaction_force_N[1].z(), delta1 = -probe.displacement_m[1].z();
  const double MOE = P1 * L * L * L / (4 * b * h * h * h * delta1);
  // Failure sequence: first step with crushing along L, first with fibre-tension damage.
  std::size_t k_crush = 0, k_crack = 0;
  unsigned int max_its = 0;
  for (std::size_t k = 1; k < r.steps.size(); ++k) {
    if (k_crush == 0 && r.steps[k].max_crushing_strain[0] > 0) k_crush = k;
    if (k_crack == 0 && r.steps[k].max_mode_damage[fibre_tension] > 0) k_crack = k;
    max_its = std::max(max_its, r.steps[k].newton_iterations);
  }
  const auto at = [&](std::size_t k) {
    std::ostringstream o;
    o << "step " << k << " (" << -head.reaction_force_N[k].z() << " N, "
      << 1e3 * -probe.displacement_m[k].z() << " mm)";
    return o.str();
  };
  if (root()) {
    std::cout << "  " << scene_name << ": MOR " << MOR / 1e6 << " MPa (table " << table.MOR / 1e6
              << ", " << 100 * (MOR / table.MOR - 1) << " %), MOE " << MOE / 1e9 << " GPa (table "
              << table.MOE / 1e9 << ", " << 100 * (MOE / table.MOE - 1) << " %); peak " << P_max
              << " N at " << at(k_peak) << "; crushing along L from " << at(k_crush)
              << "; fibre-tension damage from " << (k_crack ? at(k_crack) : "never") << "; "
              << r.load_steps << " steps, " << r.newton_iterations << " Newton its (at most "
              << max_its << " per step), " << r.cutbacks << " cutbacks, " << r.secant_retries
              << " secant retries, " << r.dofs << " DoFs, " << r.ranks << " ranks, "
              << r.wall_time_s << " s" << (r.stopped ? "; stopped: " + r.stop_message : "") << '\n';
    for (std::size_t k = 0; k < head.reaction_force_N.size(); ++k)
      std::cout << "    curve " << 1e3 * -probe.displacement_m[k].z() << " mm "
                << -head.reaction_force_N[k].z() << " N its " << r.steps[k].newton_iterations
                << " crush_L " << r.steps[k].max_crushing_strain[0] << " d_ft "
                << r.steps[k].max_mode_damage[fibre_tension] << '\n';
  }
  EXPECT_NEAR(MOR / table.MOR, 1.0, 0.15);
  EXPECT_NEAR(MOE / table.MOE, 1.0, 0.05);
  ASSERT_GT(k_crush, 0u) << "the fibres never crushed";
  ASSERT_GT(k_crack, 0u) << "the tension side never broke";
  EXPECT_LT(k_crush, k_crack) << "crushing must come before the tension failure";
  // The peak is reached, and the load falls after it: the tension failure ends the test.
  EXPECT_LT(k_peak + 1, head.reaction_force_N.size());
  // No step converged only at the iteration cap.
  EXPECT_LT(max_its,
            s.consistent_tangent ? s.max_newton_iterations_consistent : s.max_newton_iterations);
}

}  // namespace

TEST(HandbookBending, DouglasFirCoastMatchesMorAndMoeOfTheWoodHandbook) {
  check_bending("astm-d143-bending-douglas-fir.json");
}
