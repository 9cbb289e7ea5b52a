// pbdwood against fem_reference on one scene: the curved branch (tests/comparison/
// branch_curved_pull.json: scenes/branch-curved.json without gravity, clamped at the base, a
// sideways force of 20 N along y spread over the tip), both programs run through their command
// lines, their summary.json compared.
//  - pbdwood: "mode": "static" (each frame an equilibrium, global solver, tolerance 1e-6), 8 mm
//    spacing, the scene's stiffness mapping (docs/solver.md).
//  - fem_reference: P2 on the tetrahedra it generates for the skeleton, the default resolution
//    (2 edges per least radius), 2 ranks, damage model on (the preset material).
// Asserted: the load's mean displacement along the force agrees within 10 % (the calibration
// target of the issue; the PBD model's stiffness mapping is uncalibrated, docs/solver.md), both
// runs stayed elastic (fem: no damage and no crushing, i.e. every failure index below 1, where
// its damage and plasticity start; pbdwood: its largest failure index per mode below 1).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json run(const std::string& command, const fs::path& out) {
  fs::remove_all(out);
  const std::string line = command + " --out " + out.string() + " > " + out.string() + ".log 2>&1";
  const int status = std::system(line.c_str());
  EXPECT_EQ(status, 0) << line << " (see " << out.string() << ".log)";
  std::ifstream in(out / "summary.json");
  if (!in) {
    ADD_FAILURE() << "no " << (out / "summary.json").string();
    return json::object();
  }
  return json::parse(in);
}

/// The named load's displacement along its force direction (unit y here) [m].
double along_force(const json& summary, const std::string& name) {
  for (const json& l : summary.at("loads"))
    if (l.at("name") == name) return l.at("displacement_m").at(1).get<double>();
  ADD_FAILURE() << "no load " << name << " in summary.json";
  return 0;
}

}  // namespace

TEST(BranchComparison, CurvedBranchTipWithinTenPercent) {
  const fs::path out = fs::path(PBDWOOD_COMPARISON_OUT);
  fs::create_directories(out);
  const std::string scene = PBDWOOD_COMPARISON_SCENE;
  const json pbd = run(std::string(PBDWOOD_EXE) + " run " + scene, out / "pbdwood");
  const json fem =
      run(std::string(PBDWOOD_FEM_MPIEXEC) + " " + PBDWOOD_FEM_EXE + " run --quiet " + scene,
          out / "fem");
  ASSERT_FALSE(pbd.empty() || fem.empty());
  // fem_reference wrote the mesh it generated and solved on.
  EXPECT_TRUE(fs::is_regular_file(out / "fem" / "mesh.msh"));
  const double u_pbd = along_force(pbd, "tip"), u_fem = along_force(fem, "tip");
  std::cout << "  tip along the force: pbdwood " << u_pbd << " m, fem_reference " << u_fem << " m ("
            << fem.at("cells") << " tetrahedra, " << fem.at("dofs") << " DoFs), ratio pbd / fem "
            << u_pbd / u_fem << "\n";
  EXPECT_GT(u_fem, 0);
  EXPECT_NEAR(u_pbd / u_fem, 1.0, 0.10);
  // Elastic range: the FE's damage (tension, shear) and crushing (compression) start where a
  // failure index reaches 1, so none of them having started means every index stayed below 1.
  EXPECT_TRUE(fem.at("damage_model").get<bool>());
  EXPECT_EQ(fem.at("max_damage").get<double>(), 0.0);
  for (const json& c : fem.at("max_crushing_strain")) EXPECT_EQ(c.get<double>(), 0.0);
  for (const auto& [mode, index] : pbd.at("max_failure_index").items())
    EXPECT_LT(index.get<double>(), 1.0) << mode;
}
