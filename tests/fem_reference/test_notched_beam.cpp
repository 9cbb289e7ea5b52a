// Mesh objectivity of the crack band damage model: the notched three-point bend of
// scenes/spruce-notched-3pb-gf90.json on its own mesh and refined twice (16, 32 and 64 cells
// through the depth) must give the same peak load and the same dissipated energy to 5 %.
//
// The beam has the grain orientation of the G_f90 test of Larsen & Gustafsson (1990): the grain
// runs through the depth, so the crack grows from the notch along the grain and opens across it
// (mode I, G_f90). It rests on line rollers at its ends and is pushed down by a narrow punch at
// mid-span. Three zones are kept elastic (fem.elastic_regions), standing in for a test rig's
// steel: the support corners and a loading head 9.8 x 2.5 mm under the punch. Without the head,
// the wood under the rigid punch crushes across the grain (f_c90) at its singular edges, which
// depends on h and lowers the peak by 9 % on the scene's mesh. The run ends at 0.7 mm, with
// the load down to two thirds of the peak and the crack just below the head. The crack band
// (Bazant & Oh 1983) fixes the energy per unit crack area whatever h, provided the damage
// localises in a band one cell wide: the span has an odd number of cells at every level, mid-span
// is the centre of a cell column, the notch removes that column, and the band above it is one
// column, not a symmetric pair (which would dissipate twice the energy).
//
// Why 5 % (Jirasek & Bauer 2012, Comput. Struct. 110-111): what remains mesh dependent is (a)
// the notch width, one cell (a sharp crack in the limit), (b) the stress singularity at the
// notch tip, which starts the damage earlier on a finer mesh, (c) the elastic discretisation
// error of Q1 around the band, and (d) the head's width, which the non-nested meshes resolve to
// within one cell. All shrink with h. The measured figures are in docs/fem-verification.md.

#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_reference/problem_settings.hpp"
#include "wood/scene.hpp"

using namespace fem_reference;

namespace {

constexpr const char* k_gf90_scene = PBDWOOD_SCENES_DIR "/spruce-notched-3pb-gf90.json";

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

struct Notched {
  double peak_N = 0;  ///< largest downward punch force
  double peak_deflection_m = 0;
  double final_N = 0;       ///< punch force at the end of the run
  double dissipated_J = 0;  ///< D = W - Psi at the end of the run
  double work_J = 0;        ///< external work at the end of the run
  RunResult run;
  unsigned int cells_through_depth = 0;
};

/// A notched-beam scene with its mesh refined `refinement` times in the plane of bending (x, z).
/// The slice stays one cell thick in y: everything is uniform across it and its faces are free
/// (generalised plane stress), which Q1 through the thickness represents exactly. Along the span
/// the count is made odd (35 k - 1 for even 35 k), so that mid-span is the centre of a cell
/// column at every level: the notch removes that one column, and the crack band above it is one
/// column wide, not a symmetric pair (which would dissipate twice the energy).
Notched run_notched(const char* scene_file, unsigned int refinement,
                    std::optional<double> viscosity_s = std::nullopt) {
  const wood::Scene scene = wood::load_scene(scene_file);
  ProblemSettings s = settings_from_scene(scene);
  s.cells[0] *= refinement;
  if (refinement > 1 && s.cells[0] % 2 == 0) s.cells[0] -= 1;
  s.cells[2] *= refinement;
  if (viscosity_s) s.viscosity_s = *viscosity_s;
  s.progress = std::getenv("PBDWOOD_NOTCHED_CURVE") != nullptr;
  OrthotropicProblem<3> problem(scene, s, MPI_COMM_WORLD);
  Notched r;
  r.run = problem.run();
  r.cells_through_depth = s.cells[2];
  const HandleHistory& punch = r.run.handle("punch");
  for (std::size_t k = 0; k < punch.reaction_force_N.size(); ++k) {
    const double F = -punch.reaction_force_N[k].z();  // the punch pushes down on the beam
    if (F > r.peak_N) {
      r.peak_N = F;
      r.peak_deflection_m = -punch.displacement_m[k].z();
    }
  }
  r.final_N = -punch.reaction_force_N.back().z();
  if (root() && std::getenv("PBDWOOD_NOTCHED_CURVE") != nullptr)
    for (std::size_t k = 0; k < punch.reaction_force_N.size(); ++k)
      std::cout << "    curve " << 1e3 * -punch.displacement_m[k].z() << " mm "
                << -punch.reaction_force_N[k].z() << " N D " << r.run.steps[k].dissipated_energy_J
                << " J dmax " << r.run.steps[k].max_damage << " its "
                << r.run.steps[k].newton_iterations << '\n';
  r.dissipated_J = r.run.steps.back().dissipated_energy_J;
  r.work_J = r.run.steps.back().external_work_J;
  if (root())
    std::cout << "  notched 3PB, " << r.cells_through_depth
              << " cells through the depth, eta = " << s.viscosity_s << " s: peak " << r.peak_N
              << " N at " << 1e3 * r.peak_deflection_m << " mm, final " << r.final_N
              << " N, dissipated " << r.dissipated_J << " J of work " << r.work_J << " J, "
              << r.run.load_steps << " steps, " << r.run.newton_iterations << " Newton its, "
              << r.run.cutbacks << " cutbacks, " << r.run.dofs << " DoFs, " << r.run.wall_time_s
              << " s\n";
  return r;
}

/// The run went past the peak: the end force is clearly below the peak (softening was traced,
/// not a plateau), and the load path was completed.
void expect_past_peak(const Notched& r) {
  EXPECT_FALSE(r.run.stopped) << r.run.stop_message;
  EXPECT_LT(r.final_N, 0.8 * r.peak_N);
  EXPECT_GT(r.dissipated_J, 0);
}

double relative(double a, double reference) { return std::abs(a - reference) / reference; }

}  // namespace

// The scene's geometry and supports, elastic (damage off), one load step: the cutout removes
// exactly the cells whose centre it contains (1 x 1 x 4 of the 35 x 1 x 8 mesh); the punch force
// is carried by the two rollers alone (equilibrium, to the CG tolerance 1e-10), in equal parts
// (the beam, notch, punch and supports are mirror symmetric about mid-span x = 43.75 mm, and an
// orthotropic material with L along x is mirror symmetric too); and rollers, which let the bottom
// fibres slide, give a softer beam than clamps on the same boxes, which hold them (arching).
TEST(NotchedBeam, ElasticRollersCarryThePunchSymmetrically) {
  wood::Scene scene = wood::load_scene(PBDWOOD_SCENES_DIR "/spruce-notched-3pb.json");
  ProblemSettings s = settings_from_scene(scene);
  s.damage = false;
  s.load_steps = 1;
  const auto punch_force = [&](const wood::Scene& sc, RunResult& out) {
    OrthotropicProblem<3> problem(sc, s, MPI_COMM_WORLD);
    out = problem.run();
    return -out.handle("punch").reaction_force_N.back().z();
  };
  RunResult rollers, clamps;
  const double F = punch_force(scene, rollers);
  EXPECT_EQ(rollers.cells, 35u * 1u * 8u - 4u);
  const Eigen::Vector3d left = rollers.handle("left").reaction_force_N.back();
  const Eigen::Vector3d right = rollers.handle("right").reaction_force_N.back();
  EXPECT_GT(F, 0);
  EXPECT_NEAR((left.z() + right.z()) / F, 1.0, 1e-8);
  EXPECT_NEAR(left.z() / right.z(), 1.0, 1e-7);
  for (auto& support : scene.supports) support.type = wood::Support::Type::clamp;
  const double F_clamped = punch_force(scene, clamps);
  if (root())
    std::cout << "  elastic notched beam at 1 mm: rollers " << F << " N (" << left.z() << " + "
              << right.z() << "), clamps " << F_clamped << " N\n";
  EXPECT_GT(F_clamped, F);
}

// Label sweep (~10 s on 2 ranks): the scene's own mesh (16 cells through the depth) traces the peak
// and the load drop after it. PBDWOOD_NOTCHED_SCENE, PBDWOOD_NOTCHED_REFINEMENT and
// PBDWOOD_NOTCHED_ETA select another scene, mesh and viscosity for studies;
// PBDWOOD_NOTCHED_CURVE=1 prints the progress and the load-deflection curve.
TEST(NotchedBeamSweep, SceneMeshGoesPastThePeak) {
  const char* eta = std::getenv("PBDWOOD_NOTCHED_ETA");
  const char* ref = std::getenv("PBDWOOD_NOTCHED_REFINEMENT");
  const char* scene = std::getenv("PBDWOOD_NOTCHED_SCENE");
  const Notched r =
      run_notched(scene ? scene : k_gf90_scene, ref ? static_cast<unsigned int>(std::atoi(ref)) : 1,
                  eta ? std::optional<double>(std::atof(eta)) : std::nullopt);
  expect_past_peak(r);
}

// Label sweep, its own CTest entry (~8 min on 2 ranks): the scene's mesh and two refinements.
// Peak load and dissipated energy at the end of the run (0.7 mm) of each mesh within 5 % of the
// finest (see the header for why 5 %).
TEST(NotchedBeamObjectivity, PeakLoadAndDissipationAreMeshObjective) {
  const Notched r1 = run_notched(k_gf90_scene, 1), r2 = run_notched(k_gf90_scene, 2),
                r4 = run_notched(k_gf90_scene, 4);
  for (const Notched* r : {&r1, &r2, &r4}) expect_past_peak(*r);
  for (const Notched* r : {&r1, &r2}) {
    EXPECT_LT(relative(r->peak_N, r4.peak_N), 0.05)
        << r->cells_through_depth << " cells: peak " << r->peak_N << " N vs " << r4.peak_N;
    EXPECT_LT(relative(r->dissipated_J, r4.dissipated_J), 0.05)
        << r->cells_through_depth << " cells: dissipated " << r->dissipated_J << " J vs "
        << r4.dissipated_J;
  }
}
