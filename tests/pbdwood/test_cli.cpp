// The program's contract: `--help` prints the usage and exits 0; a bad command line or a bad
// scene is one clear message (naming the file and the key) and exit 2; a numerical blow-up is
// exit 3; a failed run leaves no output directory; a good run writes every promised file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "wood/material.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code;
  std::string err, out;  ///< what the program wrote to stderr and stdout
};

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("pbdwood_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string read_all(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `pbdwood ARGS` (ARGS as the shell splits them).
Result invoke(const std::string& args) {
  const fs::path err = temp_dir() / "stderr.txt", out = temp_dir() / "stdout.txt";
  const std::string cmd = std::string(PBDWOOD_EXECUTABLE) + " " + args + " > '" + out.string() +
                          "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status)) << cmd;
  return {WEXITSTATUS(status), read_all(err), read_all(out)};
}

Result run(const fs::path& scene, const fs::path& out) {
  return invoke("run '" + scene.string() + "' --out '" + out.string() + "' --quiet");
}

fs::path write_scene(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p;
}

const char* kGood = R"({
  "name": "tiny",
  "geometry": {"type": "box", "size": [0.06, 0.02, 0.02]},
  "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
  "material": {"preset": "sitka-spruce"},
  "supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [0.01, 1, 1]]}],
  "loads": [{"name": "tip", "type": "force", "box": [[0.05, -1, -1], [1, 1, 1]], "value": [0, 0, -1], "ramp_s": 0.002}],
  "end_time_s": 0.005,
  "pbd": {"spacing_m": 0.01, "dt_s": 0.001, "substeps": 5, "iterations": 2, "damping_per_s": 50}
})";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

void expect_rejected(const std::string& name, const std::string& text, const std::string& key) {
  const fs::path scene = write_scene(name, text);
  const fs::path out = temp_dir() / ("out_" + name);
  const Result r = run(scene, out);
  EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
  EXPECT_NE(r.err.find(scene.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(key), std::string::npos) << "expected key '" << key << "' in: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << "no output directory for a rejected scene";
  for (const auto& entry : fs::directory_iterator(temp_dir()))
    EXPECT_EQ(entry.path().filename().string().find(".out_" + name), std::string::npos)
        << "staging left behind: " << entry.path();
}

TEST(Cli, RejectsEachKindOfBadScene) {
  expect_rejected("empty.json", "", "(json)");
  {
    const fs::path out = temp_dir() / "out_nofile";
    const Result r = run(temp_dir() / "does-not-exist.json", out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("does-not-exist.json"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  expect_rejected("badjson.json", "{\"name\": ", "(json)");
  expect_rejected("unknown.json",
                  replace(kGood, "\"end_time_s\"", "\"colour\": \"red\", \"end_time_s\""),
                  "colour");
  expect_rejected("typo.json", replace(kGood, "\"end_time_s\"", "\"end_time\""), "end_time");
  expect_rejected("type.json", replace(kGood, "\"end_time_s\": 0.005", "\"end_time_s\": \"soon\""),
                  "end_time_s");
  expect_rejected("modulus.json",
                  replace(kGood, "{\"preset\": \"sitka-spruce\"}",
                          "{\"preset\": \"sitka-spruce\", \"E_R\": -1e9}"),
                  "material.E_R");
  expect_rejected("poisson.json",
                  replace(kGood, "{\"preset\": \"sitka-spruce\"}",
                          "{\"preset\": \"sitka-spruce\", \"nu_LT\": 7}"),
                  "material.nu_LT");
  expect_rejected("missing_key.json", replace(kGood, "\"end_time_s\": 0.005,", ""), "end_time_s");
  expect_rejected(
      "preset.json",
      replace(kGood, "\"spacing_m\": 0.01,", "\"preset\": \"fastest\", \"spacing_m\": 0.01,"),
      "pbd.preset");
  expect_rejected(
      "static_gauss_seidel.json",
      replace(kGood, "\"spacing_m\": 0.01,",
              "\"solver\": \"gauss-seidel\", \"mode\": \"static\", \"spacing_m\": 0.01,"),
      "pbd.mode");
  expect_rejected("components_on_force.json",
                  replace(kGood, "\"ramp_s\": 0.002",
                          "\"ramp_s\": 0.002, \"components\": [false, false, true]"),
                  "loads[0].components");
  expect_rejected(
      "components_none.json",
      replace(replace(kGood, "\"type\": \"force\"", "\"type\": \"displacement\""),
              "\"ramp_s\": 0.002", "\"ramp_s\": 0.002, \"components\": [false, false, false]"),
      "loads[0].components");
  expect_rejected("empty_region.json",
                  replace(kGood, "[[0.05, -1, -1], [1, 1, 1]]", "[[2, 2, 2], [3, 3, 3]]"),
                  "loads[0].box");
  // Values the reader accepts one by one but that make a model or a run no machine holds.
  expect_rejected("too_many_sites.json",
                  replace(kGood, "\"spacing_m\": 0.01,", "\"spacing_m\": 1e-6,"), "pbd.spacing_m");
  expect_rejected("too_many_frames.json", replace(kGood, "\"dt_s\": 0.001,", "\"dt_s\": 1e-20,"),
                  "pbd.dt_s");
}

/// The example's 0.06 x 0.02 x 0.02 m bar as an OBJ surface in temp_dir().
void write_bar_obj(const std::string& name) {
  std::ofstream(temp_dir() / name)
      << "v 0 0 0\nv 0.06 0 0\nv 0 0.02 0\nv 0.06 0.02 0\nv 0 0 0.02\nv 0.06 0 0.02\n"
         "v 0 0.02 0.02\nv 0.06 0.02 0.02\n"
         "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\n"
         "f 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
}

// Surfaces that bound no solid, and regions by a physical group the surface does not have: each
// is refused by name.
TEST(Cli, RefusesSurfacesThatBoundNoSolidAndRegionsByGroup) {
  std::ofstream(temp_dir() / "beam.msh") << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  const std::string mesh = replace(kGood, "{\"type\": \"box\", \"size\": [0.06, 0.02, 0.02]}",
                                   "{\"type\": \"mesh\", \"file\": \"beam.msh\"}");
  expect_rejected("mesh_geometry.json", mesh, "geometry.file");
  // A cube without its top face: not closed.
  std::ofstream(temp_dir() / "open.obj")
      << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
         "f 1 3 4\nf 1 4 2\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\n"
         "f 2 4 8\nf 2 8 6\n";
  expect_rejected("open_surface.json", replace(mesh, "beam.msh", "open.obj"), "not closed");
  // A group the surface does not have (an OBJ has none).
  write_bar_obj("bar_without_groups.obj");
  expect_rejected("physical_group.json",
                  replace(replace(mesh, "beam.msh", "bar_without_groups.obj"),
                          "\"box\": [[-1, -1, -1], [0.01, 1, 1]]", "\"physical_group\": \"root\""),
                  "supports[0].physical_group: the surface has no physical surface \"root\" (it "
                  "has none)");
}

TEST(Cli, PrepWritesTheSamplingOfASurfaceAndRunSummarisesIt) {
  write_bar_obj("bar.obj");
  const fs::path scene =
      write_scene("bar.json", replace(kGood, "{\"type\": \"box\", \"size\": [0.06, 0.02, 0.02]}",
                                      "{\"type\": \"mesh\", \"file\": \"bar.obj\"}"));
  const fs::path prep = temp_dir() / "prep_bar";
  const Result r = invoke("prep '" + scene.string() + "' --out '" + prep.string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* f : {"particles.vtp", "groups.vtp", "summary.json", "surface.stl"})
    EXPECT_TRUE(fs::is_regular_file(prep / f)) << f;
  // The surface it sampled, 12 triangles of the bar (ASCII STL: one "facet" per triangle).
  const std::string stl = read_all(prep / "surface.stl");
  std::size_t facets = 0;
  for (std::size_t at = stl.find("facet normal"); at != std::string::npos;
       at = stl.find("facet normal", at + 1))
    ++facets;
  EXPECT_EQ(facets, 12u);
  const nlohmann::json s = nlohmann::json::parse(read_all(prep / "summary.json"));
  EXPECT_EQ(s["builder"], "sampled");
  EXPECT_GT(s["particles"].get<int>(), 10);
  EXPECT_EQ(s["sampling"]["particles"], s["particles"]);
  // The clipped cells of a box fill it (docs/solver.md: to rounding).
  EXPECT_NEAR(s["sampling"]["cell_volume_m3"].get<double>(), 0.06 * 0.02 * 0.02, 1e-12);
  const fs::path out = temp_dir() / "run_bar";
  const Result run_result = run(scene, out);
  ASSERT_EQ(run_result.exit_code, 0) << run_result.err;
  const nlohmann::json summary = nlohmann::json::parse(read_all(out / "summary.json"));
  EXPECT_EQ(summary["sampling"], s["sampling"]) << "run samples the scene as prep does";
}

/// No `.NAME.partial-PID` staging sibling of `out` is left in its parent.
void expect_no_staging_left(const fs::path& out) {
  const std::string staging = std::string(".").append(out.filename().string()).append(".partial-");
  for (const auto& entry : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(entry.path().filename().string().find(staging), std::string::npos)
        << "staging left behind: " << entry.path();
}

TEST(Cli, HelpPrintsTheUsageOfTheProgramAndOfEachSubcommand) {
  for (const char* args : {"--help", "-h"}) {
    const Result r = invoke(args);
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
    EXPECT_NE(r.out.find("Usage: pbdwood"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("run"), std::string::npos) << "lists the subcommand run: " << r.out;
    EXPECT_EQ(r.err, "");
  }
  for (const char* args : {"run --help", "run -h", "run scene.json --help"}) {
    const Result r = invoke(args);
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
    EXPECT_NE(r.out.find("Usage: pbdwood run"), std::string::npos) << r.out;
    for (const char* option : {"scene", "--out", "--quiet", "--vtk-frames"})
      EXPECT_NE(r.out.find(option), std::string::npos) << args << " lists " << option;
    EXPECT_EQ(r.err, "");
  }
}

// Each bad command line: exit 2, one line on stderr naming what is wrong, nothing written.
TEST(Cli, BadCommandLinesExitTwoWithOneLine) {
  const std::string scene = std::string("'").append(write_scene("args.json", kGood)).append("'");
  const fs::path out = temp_dir() / "out_args";
  const std::string to = " --out '" + out.string() + "'";
  const struct {
    std::string args, names;  ///< the command line, a word its message must contain
  } cases[] = {{"", "subcommand"},
               {"frobnicate", "frobnicate"},
               {"--colour", "--colour"},
               {"run", "scene"},
               {"run " + scene, "--out"},
               {"run " + scene + to + " --colour red", "--colour"},
               {"run " + scene + to + " --vtk-frames ten", "ten"},
               {"run " + scene + to + " --vtk-frames 0", "--vtk-frames"},
               {"run " + scene + to + " --vtk-frames", "--vtk-frames"},
               {"run '" + (temp_dir() / "missing.json").string() + "'" + to, "missing.json"},
               {"run " + scene + " " + scene + to, "args.json"}};
  for (const auto& c : cases) {
    const Result r = invoke(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// The Gauss-Seidel (XPBD) solver with one 10 ms substep of 2 iterations per frame, 50 times the
// 0.2 ms substep of kGood: far too long for the stiffness of spruce. The tip, whose static
// deflection under 1 N is of micrometres, is thrown at metres per second by the second frame,
// which the solver reports as a blow-up: exit 3, and no output directory.
TEST(Cli, ANumericalBlowUpExitsThreeAndWritesNothing) {
  std::string text = replace(kGood, "\"dt_s\": 0.001, \"substeps\": 5, \"iterations\": 2",
                             "\"dt_s\": 0.01, \"substeps\": 1, \"iterations\": 2");
  text = replace(text, "\"end_time_s\": 0.005", "\"end_time_s\": 0.1");
  text = replace(text, "\"spacing_m\"", "\"solver\": \"gauss-seidel\", \"spacing_m\"");
  const fs::path scene = write_scene("blowup.json", text);
  const fs::path out = temp_dir() / "out_blowup";
  const Result r = run(scene, out);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(scene.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("blow-up"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_FALSE(fs::exists(out));
  expect_no_staging_left(out);
  // Into an existing directory: the earlier run's files stay, and nothing is added.
  fs::create_directories(out);
  std::ofstream(out / "earlier.txt") << "an earlier run\n";
  EXPECT_EQ(run(scene, out).exit_code, 3);
  EXPECT_TRUE(fs::exists(out / "earlier.txt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
  expect_no_staging_left(out);
}

TEST(Cli, GoodRunWritesTheWholeContract) {
  const fs::path scene = write_scene("good.json", kGood);
  const fs::path out = temp_dir() / "out_good";
  const Result r = run(scene, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"series.pvd", "series.h5", "summary.json", "frame_000000.vtp", "frame_000005.vtp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  for (const char* key : {"method", "scene", "wall_time_s", "steps", "particles", "rods", "groups",
                          "max_displacement_m", "at_rest", "numerics", "loads"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["method"], "pbd");
  EXPECT_EQ(s["steps"], 5);
  EXPECT_EQ(s["numerics"]["substeps"], 5);
  // The global solver (the default) reports how converged the run was.
  EXPECT_EQ(s["numerics"]["solver"], "global");
  ASSERT_TRUE(s.contains("convergence"));
  for (const char* key : {"steps", "newton_iterations_per_step", "krylov_iterations_per_newton",
                          "worst_relative_residual", "unconverged_steps"})
    EXPECT_TRUE(s["convergence"].contains(key)) << key;
  EXPECT_EQ(s["convergence"]["steps"], 25);
  EXPECT_EQ(s["convergence"]["unconverged_steps"], 0);
  EXPECT_LE(s["convergence"]["worst_relative_residual"].get<double>(),
            s["numerics"]["tolerance"].get<double>());
  ASSERT_EQ(s["loads"].size(), 1u);
  EXPECT_EQ(s["loads"][0]["name"], "tip");
  EXPECT_DOUBLE_EQ(s["loads"][0]["reaction_force_N"][2].get<double>(), -1.0);
  EXPECT_EQ(s["loads"][0]["displacement_m"].size(), 3u);
  // The material as the run resolved it: the preset's numbers, as fem_reference reports them.
  const wood::Material m = wood::material_preset("sitka-spruce");
  EXPECT_EQ(s["material"]["name"], m.name);
  EXPECT_EQ(s["material"]["elastic"]["E_L"].get<double>(), m.elastic.E_L);
  EXPECT_EQ(s["material"]["strength"]["f_t90"].get<double>(), m.strength.f_t90);
  EXPECT_EQ(s["material"]["fracture"]["G_f0"].get<double>(), m.fracture.G_f0);
  // How close the end state is to breaking, mode by mode (no fracture under a 1 N tip load).
  ASSERT_TRUE(s.contains("max_failure_index"));
  for (const char* mode :
       {"fibre_tension", "fibre_compression", "matrix_tension", "matrix_compression"})
    EXPECT_LT(s["max_failure_index"][mode].get<double>(), 1.0) << mode;
  EXPECT_GT(s["max_failure_index"]["fibre_tension"].get<double>(), 0.0);
  // A second run into the same directory replaces it whole.
  ASSERT_EQ(run(scene, out).exit_code, 0);
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

// Roller supports go to the summary's `supports`, each with its reaction, which lies along the
// roller's normal (a multiple of it: exact zeros in the other components).
TEST(Cli, RollerSupportsAreReportedWithTheirReactions) {
  const std::string rollers =
      R"("supports": [{"name": "left", "type": "roller", "box": [[-1, -1, -1], [0.01, 1, 0.01]], "normal": [0, 0, 1]},
                      {"name": "right", "type": "roller", "box": [[0.05, -1, -1], [1, 1, 0.01]], "normal": [0, 0, 1]}],
        "loads": [{"name": "mid", "type": "force", "box": [[0.02, -1, 0.01], [0.04, 1, 1]], "value": [0, 0, -1], "ramp_s": 0.002}],)";
  std::string text = kGood;
  const auto from = text.find(R"("supports")"), to = text.find(R"("end_time_s")");
  text.replace(from, to - from, rollers);
  const fs::path out = temp_dir() / "out_rollers";
  const Result r = run(write_scene("rollers.json", text), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  ASSERT_EQ(s["supports"].size(), 2u);
  ASSERT_EQ(s["loads"].size(), 1u);
  EXPECT_EQ(s["supports"][0]["name"], "left");
  EXPECT_EQ(s["supports"][1]["name"], "right");
  for (const auto& support : s["supports"]) {
    EXPECT_EQ(support["reaction_force_N"][0].get<double>(), 0.0);
    EXPECT_EQ(support["reaction_force_N"][1].get<double>(), 0.0);
    EXPECT_NE(support["reaction_force_N"][2].get<double>(), 0.0);
  }
}

// With fracture on, a bar pulled apart reports that it broke, into how many pieces, when, and
// the energy its crack dissipated (the physics is Fracture.*'s; this is the summary's contract).
TEST(Cli, AFractureRunReportsItsFragmentsAndEnergy) {
  const std::string text =
      R"({"name": "pulled", "geometry": {"type": "box", "size": [0.1, 0.02, 0.02]},
      "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
      "material": {"preset": "sitka-spruce"},
      "supports": [{"name": "grip", "type": "clamp", "box": [[-1, -1, -1], [0.006, 1, 1]]}],
      "loads": [{"name": "pull", "type": "displacement", "box": [[0.094, -1, -1], [1, 1, 1]],
                 "value": [0.0015, 0, 0], "ramp_s": 1.0}],
      "gravity": [0, 0, 0], "end_time_s": 1.0,
      "pbd": {"spacing_m": 0.005, "mode": "static", "dt_s": 0.005, "fracture": true}})";
  const fs::path out = temp_dir() / "out_fracture";
  const Result r = run(write_scene("pulled.json", text), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(s["numerics"]["fracture"], true);
  EXPECT_EQ(s["fractured"], true);
  EXPECT_EQ(s["fragments"], 2);
  EXPECT_GT(s["groups_cut"].get<int>(), 0);
  const double t = s["first_fracture_time_s"].get<double>();
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 1.0);
  EXPECT_GT(s["dissipated_energy_J"].get<double>(), 0.0);
}

}  // namespace
