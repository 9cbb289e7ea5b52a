// Scene reader: the example scene parses to the right values, defaults are as documented, and
// every rejection rule of SCENE_SCHEMA.md throws "FILE: KEY PATH: problem" on one line.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "wood/scene.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string k_file = "scenes/bad-scene.json";

/// A valid scene using every section, so each case below changes exactly one thing.
json valid_scene() {
  return json::parse(R"({
    "name": "t",
    "geometry": {"type": "box", "size": [1, 0.1, 0.1]},
    "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
    "material": {"preset": "sitka-spruce"},
    "supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [0, 1, 1]]}],
    "loads": [{"name": "tip", "type": "force", "box": [[0.9, -1, -1], [1, 1, 1]],
               "value": [0, 0, -1], "ramp_s": 0.1}],
    "gravity": [0, 0, -9.81],
    "end_time_s": 1.0,
    "pbd": {"preset": "reference", "spacing_m": 0.01, "dt_s": 0.001, "substeps": 4,
            "iterations": 2, "damping_per_s": 100, "jitter": 0.1, "rest_tolerance": 1e-6,
            "voronoi_mesh": true},
    "fem": {"degree": 2, "cells_per_m": 100, "load_steps": 10, "viscosity_s": 1e-4}
  })");
}

/// Every material constant, for scenes without a preset.
json explicit_material() {
  return json::parse(R"({
    "density": 450, "E_L": 12e9, "E_R": 0.9e9, "E_T": 0.5e9,
    "G_LR": 0.75e9, "G_LT": 0.7e9, "G_RT": 0.04e9,
    "nu_LR": 0.37, "nu_LT": 0.47, "nu_RT": 0.43,
    "f_t0": 60e6, "f_c0": 38e6, "f_t90": 2.5e6, "f_c90": 4e6,
    "f_vLR": 7.9e6, "f_vLT": 7.9e6, "f_vRT": 1.8e6, "G_f0": 2e4, "G_f90": 300
  })");
}

/// Parses and returns the SceneError message, or "" if nothing was thrown.
std::string error_of(const std::string& text, const std::string& file = k_file) {
  try {
    wood::parse_scene(text, file);
  } catch (const wood::SceneError& e) {
    return e.what();
  }
  return "";
}

/// The message must be "FILE: KEY: ..." on one line and contain `problem`.
void expect_rejected(const std::string& text, const std::string& key, const std::string& problem,
                     const std::string& file = k_file) {
  const std::string msg = error_of(text, file);
  ASSERT_FALSE(msg.empty()) << "accepted, expected rejection at " << key;
  EXPECT_EQ(msg.rfind(file + ": " + key + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(problem), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(Scene, ValidSceneParses) {
  const wood::Scene s = wood::parse_scene(valid_scene().dump(), k_file);
  EXPECT_EQ(s.file, fs::path(k_file));
  EXPECT_EQ(s.gravity, Eigen::Vector3d(0, 0, -9.81));
  ASSERT_TRUE(s.pbd && s.fem);
  EXPECT_EQ(s.pbd->preset, "reference");
  EXPECT_EQ(s.pbd->substeps, 4);
  EXPECT_EQ(s.pbd->rest_tolerance, 1e-6);
  EXPECT_EQ(s.pbd->voronoi_mesh, true);
  EXPECT_EQ(s.pbd->damping_per_s, 100.0);
  EXPECT_EQ(s.fem->degree, 2);
  EXPECT_EQ(s.fem->cells_per_m, 100.0);
  EXPECT_EQ(s.fem->load_steps, 10);
  EXPECT_EQ(s.fem->viscosity_s, 1e-4);
  EXPECT_FALSE(s.fem->linear_solver.has_value());
  EXPECT_FALSE(s.fem->damage.has_value());
  EXPECT_EQ(s.loads.at(0).ramp_s, 0.1);
}

TEST(Scene, PbdSolverKeysAreRead) {
  json j = valid_scene();
  j["pbd"]["solver"] = "gauss-seidel";
  j["pbd"]["mode"] = "static";
  j["pbd"]["tolerance"] = 1e-5;
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  EXPECT_EQ(s.pbd->solver, "gauss-seidel");
  EXPECT_EQ(s.pbd->mode, "static");
  EXPECT_EQ(s.pbd->tolerance, 1e-5);
}

TEST(Scene, FemSolverKeysAreRead) {
  json j = valid_scene();
  j["fem"]["linear_solver"] = "matrix_free";
  j["fem"]["damage"] = false;
  j["fem"]["elastic_regions"] = {{{0, -1, 0}, {0.01, 1, 0.002}}};
  const wood::Scene s = wood::parse_scene(j.dump(), "solver.json");
  ASSERT_TRUE(s.fem);
  EXPECT_EQ(s.fem->linear_solver, "matrix_free");
  EXPECT_EQ(s.fem->damage, false);
  ASSERT_EQ(s.fem->elastic_regions.size(), 1u);
  EXPECT_EQ(s.fem->elastic_regions[0].lo, Eigen::Vector3d(0, -1, 0));
  EXPECT_EQ(s.fem->elastic_regions[0].hi, Eigen::Vector3d(0.01, 1, 0.002));
}

TEST(Scene, FemDamageStepAndEndOfTestAreRead) {
  json j = valid_scene();
  j["loads"][0]["type"] = "displacement";
  j["fem"]["damage_step"] = 0.05;
  j["fem"]["end_of_test"] = {{"load", "tip"}, {"force_below_peak", 0.4}};
  const wood::Scene s = wood::parse_scene(j.dump(), "end.json");
  ASSERT_TRUE(s.fem);
  EXPECT_EQ(s.fem->damage_step, 0.05);
  ASSERT_TRUE(s.fem->end_of_test);
  EXPECT_EQ(s.fem->end_of_test->load, "tip");
  EXPECT_EQ(s.fem->end_of_test->force_below_peak, 0.4);
}

TEST(Scene, ExampleCantileverHasTheRightValues) {
  const wood::Scene s = wood::load_scene(PBDWOOD_EXAMPLE_SCENE);
  EXPECT_EQ(s.name, "spruce-cantilever");
  EXPECT_EQ(s.geometry.type, wood::Geometry::Type::box);
  EXPECT_EQ(s.geometry.size, Eigen::Vector3d(0.5, 0.05, 0.05));
  EXPECT_EQ(s.fibers.frame_at(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  EXPECT_EQ(s.material.name, "sitka-spruce");
  EXPECT_EQ(s.material.elastic.E_L, wood::material_preset("sitka-spruce").elastic.E_L);
  ASSERT_EQ(s.supports.size(), 1u);
  EXPECT_EQ(s.supports[0].name, "root");
  EXPECT_EQ(s.supports[0].box.lo, Eigen::Vector3d(-1, -1, -1));
  EXPECT_EQ(s.supports[0].box.hi, Eigen::Vector3d(0.01, 1, 1));
  ASSERT_EQ(s.loads.size(), 1u);
  EXPECT_EQ(s.loads[0].name, "tip");
  EXPECT_EQ(s.loads[0].type, wood::Load::Type::force);
  EXPECT_EQ(s.loads[0].value, Eigen::Vector3d(0, 0, -50));
  EXPECT_EQ(s.loads[0].ramp_s, 0.5);
  EXPECT_DOUBLE_EQ(s.loads[0].ramp_factor(0.25), 0.5);
  EXPECT_EQ(s.gravity, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.end_time_s, 2.0);
  ASSERT_TRUE(s.pbd.has_value());
  EXPECT_EQ(s.pbd->preset, "interactive");
  EXPECT_EQ(s.pbd->spacing_m, 0.01);
  EXPECT_FALSE(s.pbd->dt_s || s.pbd->substeps || s.pbd->iterations || s.pbd->damping_per_s);
  EXPECT_FALSE(s.pbd->jitter || s.pbd->solver || s.pbd->mode || s.pbd->tolerance);
  EXPECT_FALSE(s.fem.has_value());
}

TEST(Scene, OptionalSectionsDefault) {
  json j = valid_scene();
  for (const char* k : {"supports", "loads", "gravity", "pbd", "fem"}) j.erase(k);
  j["pbd"] = json::object();
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  EXPECT_TRUE(s.supports.empty());
  EXPECT_TRUE(s.loads.empty());
  EXPECT_EQ(s.gravity, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.pbd.has_value());
  EXPECT_FALSE(s.pbd->dt_s || s.pbd->substeps || s.pbd->preset);
  EXPECT_FALSE(s.fem.has_value());

  j = valid_scene();
  j["loads"][0].erase("ramp_s");
  EXPECT_EQ(wood::parse_scene(j.dump(), k_file).loads[0].ramp_s, 0.0);
}

TEST(Scene, FibresAreNormalisedAndTIsLCrossR) {
  json j = valid_scene();
  j["fibers"]["L"] = {0, 0, 3};
  j["fibers"]["R"] = {2, 0, 0};
  const wood::FiberField f = wood::parse_scene(j.dump(), k_file).fibers;
  EXPECT_NEAR((f.L - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-15);
  EXPECT_NEAR((f.R - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
  EXPECT_NEAR((f.T - Eigen::Vector3d::UnitY()).norm(), 0, 1e-15);  // z x x = y
  const Eigen::Matrix3d Q = f.frame_at(Eigen::Vector3d::Zero());
  EXPECT_NEAR((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm(), 0, 1e-15);
  EXPECT_NEAR(Q.determinant(), 1, 1e-15);
}

TEST(Scene, MaterialOverridesApplyOnTopOfThePreset) {
  json j = valid_scene();
  j["material"]["E_L"] = 13e9;
  const wood::Material m = wood::parse_scene(j.dump(), k_file).material;
  const wood::Material p = wood::material_preset("sitka-spruce");
  EXPECT_EQ(m.elastic.E_L, 13e9);
  EXPECT_EQ(m.elastic.E_R, p.elastic.E_R);
  EXPECT_EQ(m.fracture.G_f90, p.fracture.G_f90);
  EXPECT_NE(m.source.find("overridden in the scene: E_L"), std::string::npos) << m.source;
}

TEST(Scene, ExplicitMaterialWithoutPreset) {
  json j = valid_scene();
  j["material"] = explicit_material();
  const wood::Material m = wood::parse_scene(j.dump(), k_file).material;
  EXPECT_EQ(m.name, "custom");
  EXPECT_EQ(m.elastic.nu_RT, 0.43);
  EXPECT_EQ(m.strength.f_vRT, 1.8e6);
  EXPECT_EQ(m.fracture.G_f0, 2e4);
  EXPECT_EQ(m.density, 450);
}

TEST(Scene, MeshPathIsRelativeToTheSceneFile) {
  const fs::path dir = fs::temp_directory_path() / ("wood-test-" + std::to_string(::getpid()));
  fs::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "beam.msh") << "$MeshFormat\n";
  json j = valid_scene();
  j["geometry"] = {{"type", "mesh"}, {"file", "meshes/beam.msh"}};
  const fs::path scene_file = dir / "scene.json";
  std::ofstream(scene_file) << j.dump();
  const wood::Scene s = wood::load_scene(scene_file);
  EXPECT_EQ(s.geometry.type, wood::Geometry::Type::mesh);
  EXPECT_EQ(s.geometry.mesh_file, dir / "meshes" / "beam.msh");
  // The same text read as if it lived elsewhere does not find the mesh.
  expect_rejected(j.dump(), "geometry.file", "no such file");
  j["geometry"]["file"] = "";
  expect_rejected(j.dump(), "geometry.file", "must not be empty");
  fs::remove_all(dir);
}

// --- file and document level ----------------------------------------------------------------

TEST(SceneFile, MissingFile) {
  const std::string f = "/nonexistent/dir/scene.json";
  try {
    wood::load_scene(f);
    FAIL();
  } catch (const wood::SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(f + ": (file): no such file", 0), 0u) << e.what();
  }
}

TEST(SceneFile, DirectoryIsNotAScene) {
  const std::string d = fs::temp_directory_path().string();
  try {
    wood::load_scene(d);
    FAIL();
  } catch (const wood::SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(d + ": (file): ", 0), 0u) << e.what();
  }
}

/// Loads `f` and checks the message; 0 when it was rejected as unopenable, else a reason code.
int unreadable_scene_verdict(const fs::path& f) {
  try {
    wood::load_scene(f);
    return 1;  // accepted
  } catch (const wood::SceneError& e) {
    return std::string(e.what()).rfind(f.string() + ": (file): cannot open", 0) == 0 ? 0 : 2;
  } catch (...) {
    return 3;
  }
}

TEST(SceneFile, UnreadableFile) {
  const fs::path f = fs::temp_directory_path() / ("wood-unreadable-" + std::to_string(::getpid()));
  std::ofstream(f) << valid_scene().dump();
  fs::permissions(f, fs::perms::none);
  int verdict = -1;
  if (::geteuid() != 0) {
    verdict = unreadable_scene_verdict(f);
  } else {
    // Root reads any file (CI runs as root): check in a child that drops to user "nobody".
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(10);
      ::_exit(unreadable_scene_verdict(f));
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    verdict = WEXITSTATUS(status);
  }
  fs::permissions(f, fs::perms::owner_all);
  fs::remove(f);
  EXPECT_EQ(verdict, 0)
      << "1: accepted, 2: wrong message, 3: wrong exception, 10: cannot drop to nobody";
}

TEST(SceneFile, InvalidJsonNamesLineAndColumn) {
  expect_rejected("{\n  \"name\": \"x\",\n}\n", "(json)", "line 3");
  expect_rejected("", "(json)", "invalid JSON");
}

TEST(SceneFile, TopLevelMustBeAnObject) {
  expect_rejected("[1, 2]", "(top level)", "must be an object");
}

TEST(SceneFile, DuplicateKeysAreRejectedWithTheirPath) {
  expect_rejected(R"({"name": "a", "name": "b"})", "name", "duplicate key");
  expect_rejected(R"({"loads": [{}, {"box": 1, "box": 2}]})", "loads[1].box", "duplicate key");
}

TEST(SceneFile, NonFiniteNumberRejected) {
  // JSON has no NaN/inf literal; the only way to write one is a literal that overflows a double.
  std::string text = valid_scene().dump();
  const std::string from = "\"end_time_s\":1.0";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "\"end_time_s\":1e999");
  expect_rejected(text, "(json)", "number overflow parsing '1e999'");
}

// --- one case per rule ----------------------------------------------------------------------

struct Case {
  std::string label;
  std::function<void(json&)> mutate;
  std::string key;
  std::string problem;
};
std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.label; }

class Rejects : public ::testing::TestWithParam<Case> {};

TEST_P(Rejects, NamesFileAndKey) {
  json j = valid_scene();
  GetParam().mutate(j);
  expect_rejected(j.dump(), GetParam().key, GetParam().problem);
}

// clang-format off
const Case k_cases[] = {
  // unknown keys, at every level
  {"unknown_top", [](json& j) { j["end_time"] = 1; }, "end_time", "unknown key"},
  {"unknown_geometry", [](json& j) { j["geometry"]["sise"] = 1; }, "geometry.sise", "unknown key"},
  {"unknown_mesh_key", [](json& j) { j["geometry"] = {{"type", "mesh"}, {"file", "x"}, {"size", 1}}; }, "geometry.size", "unknown key"},
  {"unknown_fibers", [](json& j) { j["fibers"]["T"] = {0, 0, 1}; }, "fibers.T", "unknown key"},
  {"unknown_material", [](json& j) { j["material"]["E_l"] = 1e10; }, "material.E_l", "unknown key"},
  {"unknown_support", [](json& j) { j["supports"][0]["value"] = 1; }, "supports[0].value", "unknown key"},
  {"unknown_load", [](json& j) { j["loads"][0]["ramp"] = 1; }, "loads[0].ramp", "unknown key"},
  {"unknown_pbd", [](json& j) { j["pbd"]["dt"] = 1; }, "pbd.dt", "unknown key"},
  {"pbd_solver_unknown", [](json& j) { j["pbd"]["solver"] = "jacobi"; }, "pbd.solver", "must be \"global\" or \"gauss-seidel\""},
  {"pbd_mode_unknown", [](json& j) { j["pbd"]["mode"] = "quasi"; }, "pbd.mode", "must be \"dynamic\" or \"static\""},
  {"pbd_tolerance_one", [](json& j) { j["pbd"]["tolerance"] = 1; }, "pbd.tolerance", "in (0, 1)"},
  {"unknown_fem", [](json& j) { j["fem"]["order"] = 1; }, "fem.order", "unknown key"},
  // missing required keys
  {"missing_name", [](json& j) { j.erase("name"); }, "name", "missing required key"},
  {"missing_geometry", [](json& j) { j.erase("geometry"); }, "geometry", "missing required key"},
  {"missing_fibers", [](json& j) { j.erase("fibers"); }, "fibers", "missing required key"},
  {"missing_material", [](json& j) { j.erase("material"); }, "material", "missing required key"},
  {"missing_end_time", [](json& j) { j.erase("end_time_s"); }, "end_time_s", "missing required key"},
  {"missing_geometry_type", [](json& j) { j["geometry"].erase("type"); }, "geometry.type", "missing required key"},
  {"missing_box_size", [](json& j) { j["geometry"].erase("size"); }, "geometry.size", "missing required key"},
  {"missing_mesh_file", [](json& j) { j["geometry"] = {{"type", "mesh"}}; }, "geometry.file", "missing required key"},
  {"missing_fibers_type", [](json& j) { j["fibers"].erase("type"); }, "fibers.type", "missing required key"},
  {"missing_fibers_L", [](json& j) { j["fibers"].erase("L"); }, "fibers.L", "missing required key"},
  {"missing_fibers_R", [](json& j) { j["fibers"].erase("R"); }, "fibers.R", "missing required key"},
  {"missing_support_name", [](json& j) { j["supports"][0].erase("name"); }, "supports[0].name", "missing required key"},
  {"missing_support_type", [](json& j) { j["supports"][0].erase("type"); }, "supports[0].type", "missing required key"},
  {"missing_support_box", [](json& j) { j["supports"][0].erase("box"); }, "supports[0].box", "missing required key"},
  {"missing_load_name", [](json& j) { j["loads"][0].erase("name"); }, "loads[0].name", "missing required key"},
  {"missing_load_type", [](json& j) { j["loads"][0].erase("type"); }, "loads[0].type", "missing required key"},
  {"missing_load_box", [](json& j) { j["loads"][0].erase("box"); }, "loads[0].box", "missing required key"},
  {"missing_load_value", [](json& j) { j["loads"][0].erase("value"); }, "loads[0].value", "missing required key"},
  {"missing_constant_without_preset", [](json& j) { j["material"] = explicit_material(); j["material"].erase("G_RT"); }, "material.G_RT", "missing required key"},
  {"missing_strength_without_preset", [](json& j) { j["material"] = explicit_material(); j["material"].erase("f_vRT"); }, "material.f_vRT", "missing required key"},
  {"missing_energy_without_preset", [](json& j) { j["material"] = explicit_material(); j["material"].erase("G_f90"); }, "material.G_f90", "missing required key"},
  {"missing_density_without_preset", [](json& j) { j["material"] = explicit_material(); j["material"].erase("density"); }, "material.density", "missing required key"},
  // wrong types
  {"name_not_string", [](json& j) { j["name"] = 3; }, "name", "must be a string"},
  {"name_empty", [](json& j) { j["name"] = ""; }, "name", "must not be empty"},
  {"geometry_not_object", [](json& j) { j["geometry"] = "box"; }, "geometry", "must be an object"},
  {"fibers_not_object", [](json& j) { j["fibers"] = json::array(); }, "fibers", "must be an object"},
  {"material_not_object", [](json& j) { j["material"] = "sitka-spruce"; }, "material", "must be an object"},
  {"size_element_string", [](json& j) { j["geometry"]["size"][1] = "0.1"; }, "geometry.size[1]", "must be a number"},
  {"size_two_elements", [](json& j) { j["geometry"]["size"] = {1, 1}; }, "geometry.size", "array of 3 numbers"},
  {"size_boolean_element", [](json& j) { j["geometry"]["size"][0] = true; }, "geometry.size[0]", "must be a number"},
  {"supports_not_array", [](json& j) { j["supports"] = json::object(); }, "supports", "must be an array"},
  {"loads_not_array", [](json& j) { j["loads"] = 1; }, "loads", "must be an array"},
  {"support_not_object", [](json& j) { j["supports"][0] = 1; }, "supports[0]", "must be an object"},
  {"gravity_two_elements", [](json& j) { j["gravity"] = {0, -9.81}; }, "gravity", "array of 3 numbers"},
  {"gravity_null_element", [](json& j) { j["gravity"][2] = nullptr; }, "gravity[2]", "must be a number"},
  {"end_time_string", [](json& j) { j["end_time_s"] = "1"; }, "end_time_s", "must be a number"},
  {"material_value_string", [](json& j) { j["material"]["E_L"] = "12e9"; }, "material.E_L", "must be a number"},
  {"preset_not_string", [](json& j) { j["material"]["preset"] = 1; }, "material.preset", "must be a string"},
  {"pbd_not_object", [](json& j) { j["pbd"] = json::array(); }, "pbd", "must be an object"},
  {"fem_not_object", [](json& j) { j["fem"] = 2; }, "fem", "must be an object"},
  {"pbd_preset_not_string", [](json& j) { j["pbd"]["preset"] = 1; }, "pbd.preset", "must be a string"},
  {"substeps_fractional", [](json& j) { j["pbd"]["substeps"] = 2.5; }, "pbd.substeps", "must be an integer"},
  {"substeps_float_literal", [](json& j) { j["pbd"]["substeps"] = 2.0; }, "pbd.substeps", "must be an integer"},
  {"iterations_string", [](json& j) { j["pbd"]["iterations"] = "2"; }, "pbd.iterations", "must be an integer"},
  {"degree_float", [](json& j) { j["fem"]["degree"] = 2.0; }, "fem.degree", "must be an integer"},
  {"load_steps_huge", [](json& j) { j["fem"]["load_steps"] = 1e3; }, "fem.load_steps", "must be an integer"},
  {"load_steps_overflow", [](json& j) { j["fem"]["load_steps"] = 4294967296LL; }, "fem.load_steps", "out of range"},
  {"dt_string", [](json& j) { j["pbd"]["dt_s"] = "0.001"; }, "pbd.dt_s", "must be a number"},
  {"ramp_string", [](json& j) { j["loads"][0]["ramp_s"] = "0"; }, "loads[0].ramp_s", "must be a number"},
  {"value_not_array", [](json& j) { j["loads"][0]["value"] = 1; }, "loads[0].value", "array of 3 numbers"},
  // value rules
  {"end_time_zero", [](json& j) { j["end_time_s"] = 0; }, "end_time_s", "must be > 0"},
  {"end_time_negative", [](json& j) { j["end_time_s"] = -1; }, "end_time_s", "must be > 0"},
  {"geometry_type_unknown", [](json& j) { j["geometry"]["type"] = "sphere"; }, "geometry.type", "\"box\", \"mesh\" or \"skeleton\""},
  {"box_size_zero", [](json& j) { j["geometry"]["size"][2] = 0; }, "geometry.size[2]", "must be > 0"},
  {"box_size_negative", [](json& j) { j["geometry"]["size"][0] = -1; }, "geometry.size[0]", "must be > 0"},
  {"mesh_missing", [](json& j) { j["geometry"] = {{"type", "mesh"}, {"file", "no-such.msh"}}; }, "geometry.file", "no such file"},
  {"fibers_type_unknown", [](json& j) { j["fibers"]["type"] = "cylindrical"; }, "fibers.type", "must be \"uniform\""},
  {"fibers_L_zero", [](json& j) { j["fibers"]["L"] = {0, 0, 0}; }, "fibers.L", "nonzero"},
  {"fibers_R_zero", [](json& j) { j["fibers"]["R"] = {0, 0, 0}; }, "fibers.R", "nonzero"},
  {"fibers_not_orthogonal", [](json& j) { j["fibers"]["R"] = {0.01, 1, 0}; }, "fibers.R", "perpendicular"},
  {"fibers_parallel", [](json& j) { j["fibers"]["R"] = {2, 0, 0}; }, "fibers.R", "perpendicular"},
  {"fibers_R_norm_overflows", [](json& j) { j["fibers"]["R"] = {1e300, 0, 0}; }, "fibers.R[0]", "magnitude in [1e-100, 1e100]"},
  {"number_above_magnitude_bound", [](json& j) { j["gravity"][2] = 1.0000001e100; }, "gravity[2]", "magnitude in [1e-100, 1e100]"},
  {"number_below_magnitude_bound", [](json& j) { j["loads"][0]["value"][2] = -0.9999999e-100; }, "loads[0].value[2]", "magnitude in [1e-100, 1e100]"},
  {"modulus_subnormal", [](json& j) { j["material"]["E_R"] = 1e-320; }, "material.E_R", "magnitude in [1e-100, 1e100]"},
  {"ground_normal_huge", [](json& j) { j["ground"] = {{"normal", {0, 0, 1e300}}, {"offset_m", 0}}; }, "ground.normal[2]", "magnitude"},
  {"preset_unknown_lists_known", [](json& j) { j["material"]["preset"] = "balsa"; }, "material.preset", "known: douglas-fir-coast, sitka-spruce, yellow-poplar"},
  {"modulus_zero_override", [](json& j) { j["material"]["E_R"] = 0; }, "material.E_R", "must be positive"},
  {"modulus_negative_explicit", [](json& j) { j["material"] = explicit_material(); j["material"]["G_LT"] = -1e9; }, "material.G_LT", "must be positive"},
  {"density_zero", [](json& j) { j["material"]["density"] = 0; }, "material.density", "must be positive"},
  {"strength_zero", [](json& j) { j["material"]["f_t90"] = 0; }, "material.f_t90", "must be positive"},
  {"energy_negative", [](json& j) { j["material"]["G_f0"] = -1; }, "material.G_f0", "must be positive"},
  {"poisson_out_of_bound", [](json& j) { j["material"]["nu_LT"] = 6.0; }, "material.nu_LT", "sqrt(E_L/E_T)"},
  {"poisson_not_positive_definite", [](json& j) { j["material"] = explicit_material(); for (const char* k : {"E_L", "E_R", "E_T"}) j["material"][k] = 1e10; for (const char* k : {"nu_LR", "nu_LT", "nu_RT"}) j["material"][k] = 0.6; }, "material.nu_RT", "positive definite"},
  {"support_type_unknown", [](json& j) { j["supports"][0]["type"] = "pin"; }, "supports[0].type", "must be \"clamp\""},
  {"support_box_lo_above_hi", [](json& j) { j["supports"][0]["box"] = {{0, 2, 0}, {1, 1, 1}}; }, "supports[0].box", "lo[1]"},
  {"support_box_one_corner", [](json& j) { j["supports"][0]["box"] = {{0, 0, 0}}; }, "supports[0].box", "must be [[lo_x"},
  {"support_box_corner_short", [](json& j) { j["supports"][0]["box"][1] = {1, 1}; }, "supports[0].box[1]", "array of 3 numbers"},
  {"support_name_empty", [](json& j) { j["supports"][0]["name"] = ""; }, "supports[0].name", "must not be empty"},
  {"duplicate_support_names", [](json& j) { j["supports"].push_back(j["supports"][0]); }, "supports[1].name", "duplicate name \"root\" (also supports[0].name)"},
  {"duplicate_name_across_supports_and_loads", [](json& j) { j["loads"][0]["name"] = "root"; }, "loads[0].name", "duplicate name \"root\" (also supports[0].name)"},
  {"load_type_unknown", [](json& j) { j["loads"][0]["type"] = "pressure"; }, "loads[0].type", "\"force\" or \"displacement\""},
  {"load_box_lo_above_hi", [](json& j) { j["loads"][0]["box"] = {{0, 0, 3}, {1, 1, 1}}; }, "loads[0].box", "lo[2]"},
  {"load_ramp_negative", [](json& j) { j["loads"][0]["ramp_s"] = -0.1; }, "loads[0].ramp_s", "must be >= 0"},
  {"load_value_short", [](json& j) { j["loads"][0]["value"] = {0, 1}; }, "loads[0].value", "array of 3 numbers"},
  // loads[].components: displacement loads only, exactly 3 booleans, at least one true
  {"components_on_a_force_load", [](json& j) { j["loads"][0]["components"] = {false, false, true}; }, "loads[0].components", "only a \"displacement\" load"},
  {"components_not_an_array", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = "z"; }, "loads[0].components", "must be an array of 3 booleans (x, y, z), got string"},
  {"components_two", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = {true, true}; }, "loads[0].components", "got an array of 2"},
  {"components_four", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = {true, true, true, true}; }, "loads[0].components", "got an array of 4"},
  {"components_number", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = {true, 1, false}; }, "loads[0].components[1]", "must be true or false, got number"},
  {"components_null", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = {true, nullptr, false}; }, "loads[0].components[1]", "must be true or false, got null"},
  {"components_string", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = {"true", true, false}; }, "loads[0].components[0]", "must be true or false, got string"},
  {"components_none", [](json& j) { j["loads"][0]["type"] = "displacement"; j["loads"][0]["components"] = {false, false, false}; }, "loads[0].components", "at least one"},
  {"components_third_load", [](json& j) {
     json l = j["loads"][0];
     l["type"] = "displacement";
     l["components"] = {false, false, true};
     for (const char* n : {"head", "grip"}) { l["name"] = n; j["loads"].push_back(l); }
     j["loads"][2]["components"] = {false, false, false};
   }, "loads[2].components", "at least one"},
  {"pbd_preset_unknown", [](json& j) { j["pbd"]["preset"] = "fast"; }, "pbd.preset", "\"interactive\" or \"reference\""},
  {"pbd_spacing_zero", [](json& j) { j["pbd"]["spacing_m"] = 0; }, "pbd.spacing_m", "must be > 0"},
  {"pbd_dt_negative", [](json& j) { j["pbd"]["dt_s"] = -1e-3; }, "pbd.dt_s", "must be > 0"},
  {"pbd_substeps_zero", [](json& j) { j["pbd"]["substeps"] = 0; }, "pbd.substeps", "must be >= 1"},
  {"pbd_iterations_negative", [](json& j) { j["pbd"]["iterations"] = -2; }, "pbd.iterations", "must be >= 1"},
  {"pbd_damping_negative", [](json& j) { j["pbd"]["damping_per_s"] = -0.01; }, "pbd.damping_per_s", "must be >= 0"},
  {"pbd_damping_fraction_key", [](json& j) { j["pbd"]["damping"] = 0.05; }, "pbd.damping", "is now damping_per_s, a rate c in 1/s"},
  {"pbd_jitter_half", [](json& j) { j["pbd"]["jitter"] = 0.5; }, "pbd.jitter", "in [0, 0.5)"},
  {"pbd_jitter_negative", [](json& j) { j["pbd"]["jitter"] = -0.1; }, "pbd.jitter", "in [0, 0.5)"},
  {"pbd_voronoi_mesh_not_boolean", [](json& j) { j["pbd"]["voronoi_mesh"] = 1; }, "pbd.voronoi_mesh", "must be true or false, got number"},
  {"pbd_rest_tolerance_zero", [](json& j) { j["pbd"]["rest_tolerance"] = 0; }, "pbd.rest_tolerance", "must be > 0"},
  {"fem_degree_zero", [](json& j) { j["fem"]["degree"] = 0; }, "fem.degree", "in 1..4"},
  {"fem_degree_five", [](json& j) { j["fem"]["degree"] = 5; }, "fem.degree", "in 1..4"},
  {"fem_cells_per_m_zero", [](json& j) { j["fem"]["cells_per_m"] = 0; }, "fem.cells_per_m", "must be > 0"},
  {"fem_load_steps_zero", [](json& j) { j["fem"]["load_steps"] = 0; }, "fem.load_steps", "must be >= 1"},
  {"cutouts_not_array", [](json& j) { j["geometry"]["cutouts"] = 1; }, "geometry.cutouts", "must be an array of boxes"},
  {"cutout_lo_above_hi", [](json& j) { j["geometry"]["cutouts"] = {{{0.5, 0, 0}, {0.4, 0.1, 0.05}}}; }, "geometry.cutouts[0]", "lo[0]"},
  {"cutout_flat", [](json& j) { j["geometry"]["cutouts"] = {{{0.5, 0, 0}, {0.5, 0.1, 0.05}}}; }, "geometry.cutouts[0]", "lo < hi on every axis"},
  {"cutout_outside", [](json& j) { j["geometry"]["cutouts"] = {{{0.4, 0, 0}, {0.6, 0.1, 0.05}}, {{2, 0, 0}, {3, 0.1, 0.05}}}; }, "geometry.cutouts[1]", "does not overlap"},
  {"cutouts_on_mesh", [](json& j) { j["geometry"] = {{"type", "mesh"}, {"file", "x"}, {"cutouts", json::array()}}; }, "geometry.cutouts", "unknown key"},
  {"roller_without_normal", [](json& j) { j["supports"][0]["type"] = "roller"; }, "supports[0].normal", "missing required key"},
  {"roller_zero_normal", [](json& j) { j["supports"][0]["type"] = "roller"; j["supports"][0]["normal"] = {0, 0, 0}; }, "supports[0].normal", "nonzero"},
  {"clamp_with_normal", [](json& j) { j["supports"][0]["normal"] = {0, 0, 1}; }, "supports[0].normal", "unknown key"},
  {"fem_viscosity_negative", [](json& j) { j["fem"]["viscosity_s"] = -1e-3; }, "fem.viscosity_s", "must be >= 0"},
  {"fem_tangent_unknown", [](json& j) { j["fem"]["tangent"] = "newton"; }, "fem.tangent", "must be \"secant\" or \"consistent\""},
  {"fem_tangent_not_string", [](json& j) { j["fem"]["tangent"] = 1; }, "fem.tangent", "string"},
  {"fem_damage_integration_unknown", [](json& j) { j["fem"]["damage_integration"] = "explicit"; }, "fem.damage_integration", "must be \"implicit\" or \"impl-ex\""},
  {"fem_damage_integration_not_string", [](json& j) { j["fem"]["damage_integration"] = true; }, "fem.damage_integration", "string"},
  {"fem_linear_solver_unknown", [](json& j) { j["fem"]["linear_solver"] = "direct"; }, "fem.linear_solver", "must be \"amg\" or \"matrix_free\""},
  {"fem_linear_solver_not_string", [](json& j) { j["fem"]["linear_solver"] = 1; }, "fem.linear_solver", "must be a string"},
  {"fem_damage_not_bool", [](json& j) { j["fem"]["damage"] = "no"; }, "fem.damage", "must be true or false"},
  {"fem_elastic_regions_not_array", [](json& j) { j["fem"]["elastic_regions"] = 1; }, "fem.elastic_regions", "must be an array of boxes"},
  {"fem_elastic_region_lo_above_hi", [](json& j) { j["fem"]["elastic_regions"] = {{{0, 0, 0}, {0.1, 0.1, 0.1}}, {{0.5, 0, 0}, {0.4, 0.1, 0.05}}}; }, "fem.elastic_regions[1]", "lo[0]"},
  {"fem_damage_step_zero", [](json& j) { j["fem"]["damage_step"] = 0; }, "fem.damage_step", "in (0, 1]"},
  {"fem_damage_step_above_one", [](json& j) { j["fem"]["damage_step"] = 1.5; }, "fem.damage_step", "in (0, 1]"},
  {"fem_end_of_test_not_object", [](json& j) { j["fem"]["end_of_test"] = 0.5; }, "fem.end_of_test", "object"},
  {"fem_end_of_test_unknown_key", [](json& j) { j["fem"]["end_of_test"] = {{"load", "tip"}, {"force_below_peak", 0.5}, {"drop", 1}}; }, "fem.end_of_test.drop", "unknown key"},
  {"fem_end_of_test_no_such_load", [](json& j) { j["fem"]["end_of_test"] = {{"load", "head"}, {"force_below_peak", 0.5}}; }, "fem.end_of_test.load", "no displacement load is named \"head\""},
  {"fem_end_of_test_force_load", [](json& j) { j["fem"]["end_of_test"] = {{"load", "tip"}, {"force_below_peak", 0.5}}; }, "fem.end_of_test.load", "no displacement load is named \"tip\""},
  {"fem_end_of_test_without_fraction", [](json& j) { j["loads"][0]["type"] = "displacement"; j["fem"]["end_of_test"] = {{"load", "tip"}}; }, "fem.end_of_test.force_below_peak", "missing required key"},
  {"fem_end_of_test_fraction_one", [](json& j) { j["loads"][0]["type"] = "displacement"; j["fem"]["end_of_test"] = {{"load", "tip"}, {"force_below_peak", 1}}; }, "fem.end_of_test.force_below_peak", "must be in (0, 1)"},
  {"fem_elastic_region_not_box", [](json& j) { j["fem"]["elastic_regions"] = {{0, 0, 0}}; }, "fem.elastic_regions[0]", "must be [[lo_x"},
};
// clang-format on

INSTANTIATE_TEST_SUITE_P(EveryRule, Rejects, ::testing::ValuesIn(k_cases),
                         [](const auto& p) { return p.param.label; });

TEST(Scene, BoundaryValuesAreAccepted) {
  json j = valid_scene();
  j["pbd"]["jitter"] = 0.0;
  j["pbd"]["damping_per_s"] = 0.0;
  j["pbd"]["substeps"] = 1;
  j["fem"]["degree"] = 4;
  j["loads"][0]["ramp_s"] = 0.0;
  j["supports"][0]["box"] = {{0, 0, 0}, {0, 0, 0}};  // lo == hi is allowed
  j["fibers"]["R"] = {1e-7, 1, 0};                   // |L.R| = 1e-7 <= 1e-6
  EXPECT_EQ(error_of(j.dump()), "");
  // The magnitude bounds are inclusive, and 0 (also -0) is always a number.
  j["gravity"] = {1e100, -1e-100, -0.0};
  EXPECT_EQ(error_of(j.dump()), "");
}

TEST(Scene, DirectionsAtTheMagnitudeBoundsNormaliseExactly) {
  json j = valid_scene();
  j["fibers"]["L"] = {1e-100, 1e-100, 0};
  j["fibers"]["R"] = {-1e100, 1e100, 0};
  j["supports"][0]["type"] = "roller";
  j["supports"][0]["normal"] = {0, 1e-100, 0};
  j["ground"] = {{"normal", {1e100, 0, 0}}, {"offset_m", 0}};
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  // 1 ulp of the normalisation: |L| = 1 and the components 1/sqrt(2) to within 2^-52.
  const double r = std::sqrt(0.5);
  EXPECT_LT((s.fibers.L - Eigen::Vector3d(r, r, 0)).norm(), 1e-15);
  EXPECT_LT((s.fibers.R - Eigen::Vector3d(-r, r, 0)).norm(), 1e-15);
  EXPECT_LT((s.fibers.T - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_EQ(s.supports[0].normal, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(s.ground.has_value());
  EXPECT_EQ(s.ground->normal, Eigen::Vector3d::UnitX());
}

}  // namespace

TEST(Scene, GroundIsParsedNormalisedAndValidated) {
  json j = valid_scene();
  j["ground"] = {{"normal", {0, 0, 2}}, {"offset_m", -0.5}};
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  ASSERT_TRUE(s.ground.has_value());
  EXPECT_DOUBLE_EQ(s.ground->normal.z(), 1.0);
  EXPECT_DOUBLE_EQ(s.ground->offset_m, -0.5);
  EXPECT_FALSE(wood::parse_scene(valid_scene().dump(), k_file).ground.has_value());

  j["ground"] = {{"normal", {0, 0, 0}}, {"offset_m", 0}};
  expect_rejected(j.dump(), "ground.normal", "zero");
  j["ground"] = {{"normal", {0, 0, 1}}};
  expect_rejected(j.dump(), "ground.offset_m", "");
  j["ground"] = {{"normal", {0, 0, 1}}, {"offset_m", 0}, {"friction", 0.5}};
  expect_rejected(j.dump(), "ground.friction", "");
  j["ground"] = 3;
  expect_rejected(j.dump(), "ground", "object");
}

TEST(Scene, ArcFibresFollowCirclesAboutTheAxis) {
  json j = valid_scene();
  j["fibers"] = {{"type", "arc"}, {"center", {0.1, 0.2, 0}}, {"axis", {0, 0, 3}}};
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  ASSERT_EQ(s.fibers.type, wood::FiberField::Type::arc);
  EXPECT_DOUBLE_EQ(s.fibers.axis.z(), 1.0);  // normalised
  // At x = center + (r cos a, r sin a, z): R radial, L tangent (R x axis), T = axis, a rotation.
  for (const double a : {0.0, 0.7, 2.0, -2.5}) {
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0);
    const Eigen::Vector3d x = s.fibers.center + 0.3 * radial + Eigen::Vector3d(0, 0, 0.05);
    const Eigen::Matrix3d Q = s.fibers.frame_at(x);
    EXPECT_LT((Q.col(1) - radial).norm(), 1e-14);
    EXPECT_LT((Q.col(0) - Eigen::Vector3d(std::sin(a), -std::cos(a), 0)).norm(), 1e-14);
    EXPECT_LT((Q.col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-14);
    EXPECT_LT((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(Q.determinant(), 1.0, 1e-14);
    EXPECT_LT((Q.col(0).cross(Q.col(1)) - Q.col(2)).norm(), 1e-14);
  }
  // On the axis the radial direction does not exist.
  EXPECT_THROW(s.fibers.frame_at(s.fibers.center + Eigen::Vector3d(0, 0, 1)), std::domain_error);
  // Degenerate and malformed input, each naming its key.
  j["fibers"]["axis"] = {0, 0, 0};
  expect_rejected(j.dump(), "fibers.axis", "nonzero");
  j["fibers"]["axis"] = {0, 0, 1};
  j["fibers"].erase("center");
  expect_rejected(j.dump(), "fibers.center", "missing required key");
  j["fibers"]["center"] = {0, 0};
  expect_rejected(j.dump(), "fibers.center", "array of 3");
  j["fibers"]["center"] = {0, 0, 0};
  j["fibers"]["L"] = {1, 0, 0};
  expect_rejected(j.dump(), "fibers.L", "unknown key");
}

TEST(Scene, SkeletonGeometryAndGrain) {
  // A fork: a trunk up z and two limbs from its top.
  json j = valid_scene();
  j["geometry"] = {{"type", "skeleton"},
                   {"segments",
                    {{{"from", {0, 0, 0}}, {"to", {0, 0, 0.5}}, {"radius", {0.04, 0.03}}},
                     {{"from", {0, 0, 0.5}}, {"to", {0.3, 0, 0.9}}, {"radius", {0.03, 0.015}}},
                     {{"from", {0, 0, 0.5}}, {"to", {-0.3, 0, 0.9}}, {"radius", {0.03, 0.015}}}}}};
  j["fibers"] = {{"type", "skeleton"}};
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  ASSERT_EQ(s.geometry.type, wood::Geometry::Type::skeleton);
  ASSERT_EQ(s.geometry.skeleton.size(), 3u);
  EXPECT_DOUBLE_EQ(s.geometry.mesh_size_m, 0.015 / 4);  // the default: the least radius / 4
  ASSERT_EQ(s.fibers.type, wood::FiberField::Type::skeleton);
  // Along the trunk, away from the fork: L up, R radial from the pith, a rotation.
  const Eigen::Matrix3d Q = s.fibers.frame_at({0.02, 0, 0.2});
  EXPECT_LT((Q.col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((Q.col(1) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(Q.determinant(), 1.0, 1e-12);
  // Along a limb, a radius past the fork: its own tangent (the trunk's weight is below 1e-15
  // there, exp(-36)).
  const Eigen::Vector3d limb = Eigen::Vector3d(0.3, 0, 0.4).normalized();
  const Eigen::Vector3d on_limb = Eigen::Vector3d(0, 0, 0.5) + 0.3 * limb;
  EXPECT_LT((s.fibers.frame_at(on_limb).col(0) - limb).norm(), 1e-12);
  // On the pith R is still normal to L.
  const Eigen::Matrix3d P = s.fibers.frame_at({0, 0, 0.25});
  EXPECT_NEAR(P.col(0).dot(P.col(1)), 0.0, 1e-14);
  EXPECT_NEAR(P.determinant(), 1.0, 1e-12);
  // At the fork the grain turns continuously: just above the joint on the trunk's axis the two
  // limbs pull equally, so L stays in the plane of the fork, between them.
  const Eigen::Vector3d L = s.fibers.frame_at({0, 0, 0.51}).col(0);
  EXPECT_NEAR(L.y(), 0.0, 1e-12);
  EXPECT_GT(L.z(), limb.z());
  // Malformed input, each naming its key.
  j["geometry"]["segments"][1]["radius"] = {0.03};
  expect_rejected(j.dump(), "geometry.segments[1].radius", "radius at from");
  j["geometry"]["segments"][1]["radius"] = {0.03, 0};
  expect_rejected(j.dump(), "geometry.segments[1].radius", "> 0");
  j["geometry"]["segments"][1]["radius"] = {0.03, 0.01};
  j["geometry"]["segments"][2]["to"] = {0, 0, 0.5};
  expect_rejected(j.dump(), "geometry.segments[2].to", "differ");
  j["geometry"]["segments"] = json::array();
  expect_rejected(j.dump(), "geometry.segments", "non-empty");
  json box = valid_scene();
  box["fibers"] = {{"type", "skeleton"}};
  expect_rejected(box.dump(), "fibers.type", "needs geometry.type");
}

TEST(Scene, PhysicalGroupRegionsOnMeshGeometry) {
  const fs::path dir = fs::temp_directory_path() / ("wood-test-pg-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "beam.msh") << "$MeshFormat\n";
  json j = valid_scene();
  j["geometry"] = {{"type", "mesh"}, {"file", "beam.msh"}};
  j["supports"][0].erase("box");
  j["supports"][0]["physical_group"] = "root";
  j["loads"][0].erase("box");
  j["loads"][0]["physical_group"] = "tip";
  const fs::path scene_file = dir / "scene.json";
  std::ofstream(scene_file) << j.dump();
  const wood::Scene s = wood::load_scene(scene_file);
  EXPECT_EQ(s.supports[0].physical_group, "root");
  EXPECT_EQ(s.loads[0].physical_group, "tip");
  // Boxes still work on a mesh and leave the group empty.
  EXPECT_TRUE(wood::parse_scene(valid_scene().dump(), k_file).supports[0].physical_group.empty());

  const auto rejected = [&](const json& scene, const std::string& key, const std::string& problem) {
    std::ofstream(scene_file) << scene.dump();
    try {
      wood::load_scene(scene_file);
      ADD_FAILURE() << "accepted, expected rejection at " << key;
    } catch (const wood::SceneError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(scene_file.string() + ": " + key + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(problem), std::string::npos) << msg;
    }
  };
  json both = j;
  both["loads"][0]["box"] = {{0, 0, 0}, {1, 1, 1}};
  rejected(both, "loads[0].physical_group", "not both");
  json neither = j;
  neither["supports"][0].erase("physical_group");
  rejected(neither, "supports[0].box", "missing required key");
  json empty = j;
  empty["supports"][0]["physical_group"] = "";
  rejected(empty, "supports[0].physical_group", "must not be empty");
  json number = j;
  number["loads"][0]["physical_group"] = 3;
  rejected(number, "loads[0].physical_group", "must be a string");
  fs::remove_all(dir);

  // A skeleton has the physical groups of the mesh fem_reference generates for it (a free end
  // seg<i>_from / seg<i>_to, bark, wood); whether the name exists is for the program to say.
  json on_skeleton = valid_scene();
  on_skeleton["geometry"] = {
      {"type", "skeleton"},
      {"segments", {{{"from", {0, 0, 0}}, {"to", {0, 0, 0.5}}, {"radius", {0.04, 0.03}}}}}};
  on_skeleton["supports"][0].erase("box");
  on_skeleton["supports"][0]["physical_group"] = "seg0_from";
  on_skeleton["loads"][0].erase("box");
  on_skeleton["loads"][0]["physical_group"] = "seg0_to";
  const wood::Scene sk = wood::parse_scene(on_skeleton.dump(), k_file);
  EXPECT_EQ(sk.supports[0].physical_group, "seg0_from");
  EXPECT_EQ(sk.loads[0].physical_group, "seg0_to");

  // A box geometry has no physical groups.
  json on_box = valid_scene();
  on_box["supports"][0].erase("box");
  on_box["supports"][0]["physical_group"] = "root";
  expect_rejected(on_box.dump(), "supports[0].physical_group", "geometry.type");
}

TEST(Scene, DisplacementComponentsDefaultToAllAndAreRead) {
  json j = valid_scene();
  EXPECT_EQ(wood::parse_scene(j.dump(), k_file).loads[0].components,
            wood::k_all_components);  // force load
  j["loads"][0]["type"] = "displacement";
  EXPECT_EQ(wood::parse_scene(j.dump(), k_file).loads[0].components,
            wood::k_all_components);  // not given
  j["loads"][0]["components"] = {false, true, false};
  const wood::Load l = wood::parse_scene(j.dump(), k_file).loads[0];
  EXPECT_EQ(l.components, (wood::Components{{false, true, false}}));
  EXPECT_FALSE(l.prescribes(0));
  EXPECT_TRUE(l.prescribes(1));
  EXPECT_FALSE(l.prescribes(2));
}

TEST(Scene, CutoutsAndRollersAreParsed) {
  json j = valid_scene();
  EXPECT_TRUE(wood::parse_scene(j.dump(), k_file).geometry.cutouts.empty());
  j["geometry"]["cutouts"] = {{{0.45, -1, -1}, {0.55, 1, 0.05}}};
  j["supports"][0] = {{"name", "left"},
                      {"type", "roller"},
                      {"box", {{0, 0, 0}, {0.1, 0.1, 0}}},
                      {"normal", {0, 0, -3}}};
  const wood::Scene s = wood::parse_scene(j.dump(), k_file);
  ASSERT_EQ(s.geometry.cutouts.size(), 1u);
  EXPECT_DOUBLE_EQ(s.geometry.cutouts[0].hi.z(), 0.05);
  EXPECT_TRUE(s.geometry.removed({0.5, 0.05, 0.01}));
  EXPECT_FALSE(s.geometry.removed({0.5, 0.05, 0.06}));
  EXPECT_FALSE(s.geometry.removed({0.4, 0.05, 0.01}));
  ASSERT_EQ(s.supports.size(), 1u);
  EXPECT_EQ(s.supports[0].type, wood::Support::Type::roller);
  EXPECT_DOUBLE_EQ(s.supports[0].normal.z(), -1.0);  // normalised
  EXPECT_EQ(wood::parse_scene(valid_scene().dump(), k_file).supports[0].type,
            wood::Support::Type::clamp);
}
