// The fem_reference command line: outputs written whole, bad input refused with one line and no
// output directory left behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path exe = PBDWOOD_FEM_REFERENCE_EXE;
const fs::path scenes = PBDWOOD_SCENES_DIR;

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("pbdwood_fem_cli_" + std::to_string(::getpid())) / name;
  fs::create_directories(p.parent_path());
  return p;
}

struct Outcome {
  int status;
  std::string err;
};

Outcome run(const std::string& args) {
  const fs::path err = scratch("stderr.txt");
  const std::string cmd = exe.string() + " " + args + " > /dev/null 2> " + err.string();
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  return {status, ss.str()};
}

nlohmann::json example_with_fem(const nlohmann::json& fem) {
  std::ifstream in(scenes / "spruce-cantilever.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["fem"] = fem;
  return j;
}

fs::path write(const std::string& name, const nlohmann::json& j) {
  const fs::path p = scratch(name);
  std::ofstream(p) << j.dump(2);
  return p;
}

bool no_partial_left(const fs::path& out) {
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    if (e.path().filename().string().find(".partial-") != std::string::npos) return false;
  return true;
}

}  // namespace

TEST(Cli, PbdSceneWithFemSectionRunsAndWritesTheContract) {
  const fs::path scene = write(
      "scene.json", example_with_fem({{"degree", 2}, {"cells_per_m", 40}, {"load_steps", 3}}));
  const fs::path out = scratch("out_ok");
  fs::remove_all(out);
  const Outcome o = run("run " + scene.string() + " --out " + out.string());
  ASSERT_EQ(o.status, 0) << o.err;
  for (const char* f : {"series.pvd", "curves.h5", "summary.json", "solution_0003.pvtu"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["method"], "fem");
  EXPECT_EQ(s["load_steps"], 3);
  EXPECT_EQ(s["newton_iterations"], 3);  // linear: one Newton iteration per step
  EXPECT_EQ(s["fractured"], false);
  EXPECT_EQ(s["ranks"], 1);
  EXPECT_EQ(s["cells"], 20 * 2 * 2);
  ASSERT_EQ(s["loads"].size(), 1u);
  EXPECT_EQ(s["loads"][0]["name"], "tip");
  EXPECT_DOUBLE_EQ(s["loads"][0]["reaction_force_N"][2].get<double>(), -50.0);
  EXPECT_LT(s["loads"][0]["displacement_m"][2].get<double>(), 0.0);
  EXPECT_NEAR(s["supports"][0]["reaction_force_N"][2].get<double>(), 50.0, 1e-6);
  EXPECT_TRUE(no_partial_left(out));
}

TEST(Cli, ExampleSceneRunsUnchanged) {
  const fs::path out = scratch("out_example");
  const Outcome o =
      run("run " + (scenes / "spruce-cantilever.json").string() + " --out " + out.string());
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

TEST(Cli, BadInputIsRefusedWithOneLineAndNoOutput) {
  const fs::path out = scratch("out_bad");
  fs::remove_all(out);
  const std::string cases[] = {
      "run " + scratch("does_not_exist.json").string() + " --out " + out.string(),
      "run " + write("bad_degree.json", example_with_fem({{"degree", 9}})).string() + " --out " +
          out.string(),
      "run " + write("bad_steps.json", example_with_fem({{"load_steps", 0}})).string() + " --out " +
          out.string(),
      // The matrix-free solver with the damage model on (the preset's strengths).
      "run " +
          write("mf_damage.json", example_with_fem({{"linear_solver", "matrix_free"}})).string() +
          " --out " + out.string(),
      "run " + (scenes / "spruce-cantilever.json").string(),  // no --out
      "frobnicate"};
  for (const auto& args : cases) {
    const Outcome o = run(args);
    EXPECT_NE(o.status, 0) << args;
    EXPECT_FALSE(o.err.empty()) << args;
    EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << "not one line: " << o.err;
    EXPECT_FALSE(fs::exists(out)) << args;
    EXPECT_TRUE(no_partial_left(out)) << args;
  }
}

// fem.linear_solver "matrix_free" from a scene file (with fem.damage false): the same contract and
// the same answer as the assembled path. Both stop CG at rtol 1e-10, so the handle results agree to
// 1e-8 relative (tests/fem_reference/test_matrix_free.cpp).
TEST(Cli, MatrixFreeSceneGivesTheAssembledAnswer) {
  nlohmann::json summary[2];
  const char* solvers[2] = {"amg", "matrix_free"};
  for (int k = 0; k < 2; ++k) {
    const fs::path scene = write(std::string("elastic_") + solvers[k] + ".json",
                                 example_with_fem({{"cells_per_m", 40},
                                                   {"load_steps", 3},
                                                   {"damage", false},
                                                   {"linear_solver", solvers[k]}}));
    const fs::path out = scratch(std::string("out_") + solvers[k]);
    fs::remove_all(out);
    const Outcome o = run("run " + scene.string() + " --out " + out.string());
    ASSERT_EQ(o.status, 0) << o.err;
    for (const char* f : {"series.pvd", "curves.h5", "summary.json", "solution_0003.pvtu"})
      EXPECT_TRUE(fs::exists(out / f)) << f;
    std::ifstream in(out / "summary.json");
    summary[k] = nlohmann::json::parse(in);
    EXPECT_EQ(summary[k]["fem"]["linear_solver"], solvers[k]);
    EXPECT_EQ(summary[k]["damage_model"], false);
    EXPECT_EQ(summary[k]["newton_iterations"], 3);
    EXPECT_NEAR(summary[k]["supports"][0]["reaction_force_N"][2].get<double>(), 50.0, 1e-6);
  }
  for (const char* group : {"loads", "supports"})
    for (const char* key : {"displacement_m", "reaction_force_N"}) {
      double diff = 0, norm = 0;
      for (int c = 0; c < 3; ++c) {
        const double a = summary[0][group][0][key][c].get<double>();
        const double b = summary[1][group][0][key][c].get<double>();
        diff += (a - b) * (a - b);
        norm += a * a;
      }
      if (norm > 0)
        EXPECT_LT(std::sqrt(diff / norm), 1e-8) << group << " " << key;
      else
        EXPECT_EQ(diff, 0.0) << group << " " << key;
    }
}
