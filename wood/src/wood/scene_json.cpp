// Scene JSON reader with strict validation. The schema is documented in wood/SCENE_SCHEMA.md;
// keep the two in step. Every problem throws SceneError "FILE: KEY PATH: problem" on one line,
// and nothing is returned until the whole scene has been checked.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string_view>
#include <type_traits>

#include "wood/fibre_file.hpp"
#include "wood/scene.hpp"

namespace wood {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

/// Orthogonality tolerance for the fibre directions, after normalisation.
constexpr double k_fiber_orthogonality_tol = 1e-6;

/// Every number a scene gives is 0 or has a magnitude in [k_min_magnitude, k_max_magnitude].
/// Invariant: any product or quotient of up to three accepted numbers (a stiffness E A / L, a
/// mass density * volume, a step count end_time / dt) lies within [1e-300, 1e300], so it is a
/// finite, normal double (DBL_MAX ~ 1.8e308, DBL_MIN ~ 2.2e-308). Physical scenes lie far inside:
/// moduli ~ 1e10 Pa, lengths ~ 1e-3..1e2 m, steps ~ 1e-6 s.
constexpr double k_max_magnitude = 1e100;
constexpr double k_min_magnitude = 1e-100;

// ---------------------------------------------------------------------------------------------
// Messages and key paths

/// Carries the file name into every message.
struct Context {
  std::string file;
  fs::path dir;  ///< the scene file's directory, for relative mesh paths
};

[[noreturn]] void fail(const Context& ctx, const std::string& path, const std::string& problem) {
  std::string msg = ctx.file + ": " + path + ": " + problem;
  for (char& c : msg)
    if (c == '\n' || c == '\r') c = ' ';  // the contract is one line
  throw SceneError(msg);
}

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string join(std::initializer_list<std::string_view> words) {
  std::string out;
  for (auto w : words) out += (out.empty() ? "" : ", ") + std::string(w);
  return out;
}

std::string show(const json& v) { return v.dump(); }

// ---------------------------------------------------------------------------------------------
// Typed access. `path` is always the path of the value being read.

const json& require_object(const Context& ctx, const json& v, const std::string& path) {
  if (!v.is_object()) fail(ctx, path, std::string("must be an object, got ") + v.type_name());
  return v;
}

/// Rejects every key of `obj` not in `allowed` (typos must not pass silently).
void reject_unknown_keys(const Context& ctx, const json& obj, const std::string& path,
                         std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : obj.items()) {
    bool known = false;
    for (auto a : allowed) known = known || key == a;
    if (!known) fail(ctx, child(path, key), "unknown key (allowed here: " + join(allowed) + ")");
  }
}

const json* find(const json& obj, std::string_view key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& require_key(const Context& ctx, const json& obj, std::string_view key,
                        const std::string& path) {
  const json* v = find(obj, key);
  if (!v) fail(ctx, child(path, key), "missing required key");
  return *v;
}

double as_number(const Context& ctx, const json& v, const std::string& path) {
  if (!v.is_number()) fail(ctx, path, std::string("must be a number, got ") + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(ctx, path, "must be finite");
  const double a = std::abs(x);
  if (a != 0 && !(a >= k_min_magnitude && a <= k_max_magnitude))
    fail(ctx, path,
         "must be 0 or of magnitude in [1e-100, 1e100] (so that products and quotients of scene "
         "numbers stay finite), got " +
             show(v));
  return x;
}

int as_integer(const Context& ctx, const json& v, const std::string& path) {
  // JSON keeps 2 and 2.0 apart; a count written as 2.0 or 2.5 is rejected rather than truncated.
  if (!v.is_number_integer())
    fail(ctx, path,
         std::string("must be an integer, got ") + (v.is_number() ? show(v) : v.type_name()));
  if (v.is_number_unsigned() ? v.get<std::uint64_t>() > std::numeric_limits<int>::max()
                             : (v.get<std::int64_t>() > std::numeric_limits<int>::max() ||
                                v.get<std::int64_t>() < std::numeric_limits<int>::min()))
    fail(ctx, path, "integer " + show(v) + " out of range");
  return v.get<int>();
}

std::string as_string(const Context& ctx, const json& v, const std::string& path) {
  if (!v.is_string()) fail(ctx, path, std::string("must be a string, got ") + v.type_name());
  return v.get<std::string>();
}

Eigen::Vector3d as_vector3(const Context& ctx, const json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 3)
    fail(ctx, path,
         "must be an array of 3 numbers, got " + (v.is_array()
                                                      ? "an array of " + std::to_string(v.size())
                                                      : std::string(v.type_name())));
  Eigen::Vector3d out;
  for (std::size_t i = 0; i < 3; ++i) out[Eigen::Index(i)] = as_number(ctx, v[i], index(path, i));
  return out;
}

/// A direction: a nonzero 3-vector, returned with unit length. The norm is taken after scaling
/// by the largest |component| (as LAPACK's dnrm2 does), so that neither squaring a huge component
/// overflows (|1e300|^2 = inf would turn the unit vector into zeros) nor squaring a tiny one
/// underflows: the scaled vector has components in [-1, 1], one of them +-1, and norm in
/// [1, sqrt(3)].
Eigen::Vector3d as_direction(const Context& ctx, const json& v, const std::string& path) {
  const Eigen::Vector3d d = as_vector3(ctx, v, path);
  const double scale = d.cwiseAbs().maxCoeff();
  if (!(scale > 0)) fail(ctx, path, "must be a nonzero vector");
  const Eigen::Vector3d u = d / scale;
  return u / u.norm();
}

/// [[lo_x, lo_y, lo_z], [hi_x, hi_y, hi_z]] with lo <= hi componentwise.
Box as_box(const Context& ctx, const json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 2)
    fail(ctx, path, "must be [[lo_x, lo_y, lo_z], [hi_x, hi_y, hi_z]]");
  Box box{as_vector3(ctx, v[0], index(path, 0)), as_vector3(ctx, v[1], index(path, 1))};
  for (int i = 0; i < 3; ++i)
    if (box.lo[i] > box.hi[i])
      fail(ctx, path,
           "lo[" + std::to_string(i) + "] = " + show(v[0][std::size_t(i)]) + " exceeds hi[" +
               std::to_string(i) + "] = " + show(v[1][std::size_t(i)]));
  return box;
}

double require_number(const Context& ctx, const json& obj, std::string_view key,
                      const std::string& path) {
  return as_number(ctx, require_key(ctx, obj, key, path), child(path, key));
}

std::optional<double> optional_number(const Context& ctx, const json& obj, std::string_view key,
                                      const std::string& path) {
  const json* v = find(obj, key);
  if (!v) return std::nullopt;
  return as_number(ctx, *v, child(path, key));
}

std::optional<int> optional_integer(const Context& ctx, const json& obj, std::string_view key,
                                    const std::string& path) {
  const json* v = find(obj, key);
  if (!v) return std::nullopt;
  return as_integer(ctx, *v, child(path, key));
}

// Range rules. Each returns its argument so reads and checks compose in one line.
double positive(const Context& ctx, double x, const std::string& path) {
  if (!(x > 0)) fail(ctx, path, "must be > 0, got " + show(x));
  return x;
}
template <class T>
std::optional<T> check(const Context& ctx, std::optional<T> x, const std::string& path,
                       std::type_identity_t<bool (*)(T)> ok, const char* rule) {
  if (x && !ok(*x)) fail(ctx, path, std::string("must be ") + rule + ", got " + show(*x));
  return x;
}

// ---------------------------------------------------------------------------------------------
// Sections

/// The existing, readable regular file named by `obj.file`, a relative path taken from the scene
/// file's directory.
fs::path input_file(const Context& ctx, const json& obj, const std::string& path) {
  const std::string file_path = child(path, "file");
  const fs::path rel = as_string(ctx, require_key(ctx, obj, "file", path), file_path);
  if (rel.empty()) fail(ctx, file_path, "must not be empty");
  const fs::path file = rel.is_absolute() ? rel : ctx.dir / rel;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    fail(ctx, file_path,
         "no such file: " + file.string() +
             " (relative paths are taken from the scene file's directory)");
  if (!std::ifstream(file)) fail(ctx, file_path, "cannot read " + file.string());
  return file;
}

Geometry parse_geometry(const Context& ctx, const json& v, const std::string& path) {
  require_object(ctx, v, path);
  const std::string type = as_string(ctx, require_key(ctx, v, "type", path), child(path, "type"));
  Geometry g;
  if (type == "box") {
    reject_unknown_keys(ctx, v, path, {"type", "size", "cutouts"});
    g.type = Geometry::Type::box;
    const std::string size_path = child(path, "size");
    g.size = as_vector3(ctx, require_key(ctx, v, "size", path), size_path);
    for (std::size_t i = 0; i < 3; ++i) positive(ctx, g.size[Eigen::Index(i)], index(size_path, i));
    if (const json* cutouts = find(v, "cutouts")) {
      const std::string list_path = child(path, "cutouts");
      if (!cutouts->is_array())
        fail(ctx, list_path, std::string("must be an array of boxes, got ") + cutouts->type_name());
      for (std::size_t k = 0; k < cutouts->size(); ++k) {
        const std::string box_path = index(list_path, k);
        const Box b = as_box(ctx, (*cutouts)[k], box_path);
        // A flat cutout removes no material, one outside the box neither: both are typos.
        for (int i = 0; i < 3; ++i) {
          if (!(b.lo[i] < b.hi[i]))
            fail(ctx, box_path,
                 "must have lo < hi on every axis (a flat cutout removes nothing), axis " +
                     std::to_string(i));
          if (!(b.lo[i] < g.size[i] && b.hi[i] > 0))
            fail(ctx, box_path,
                 "does not overlap the geometry box [0, size] on axis " + std::to_string(i));
        }
        g.cutouts.push_back(b);
      }
    }
  } else if (type == "mesh") {
    reject_unknown_keys(ctx, v, path, {"type", "file", "scale"});
    g.type = Geometry::Type::mesh;
    if (const auto scale = check(
            ctx, optional_number(ctx, v, "scale", path), child(path, "scale"),
            [](double x) { return x > 0; }, "> 0"))
      g.scale = *scale;
    g.mesh_file = input_file(ctx, v, path);
  } else if (type == "skeleton") {
    reject_unknown_keys(ctx, v, path, {"type", "segments", "mesh_size_m"});
    g.type = Geometry::Type::skeleton;
    const std::string seg_path = child(path, "segments");
    const json& segs = require_key(ctx, v, "segments", path);
    if (!segs.is_array() || segs.empty()) fail(ctx, seg_path, "must be a non-empty array");
    double smallest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const std::string sp = seg_path + "[" + std::to_string(i) + "]";
      require_object(ctx, segs[i], sp);
      reject_unknown_keys(ctx, segs[i], sp, {"from", "to", "radius"});
      SkeletonSegment s;
      s.from = as_vector3(ctx, require_key(ctx, segs[i], "from", sp), child(sp, "from"));
      s.to = as_vector3(ctx, require_key(ctx, segs[i], "to", sp), child(sp, "to"));
      if (!((s.to - s.from).norm() > 0)) fail(ctx, child(sp, "to"), "must differ from \"from\"");
      const std::string rp = child(sp, "radius");
      const json& r = require_key(ctx, segs[i], "radius", sp);
      if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
        fail(ctx, rp, "must be [radius at from, radius at to] in metres");
      s.radius_from = r[0].get<double>();
      s.radius_to = r[1].get<double>();
      if (!(s.radius_from > 0 && s.radius_to > 0)) fail(ctx, rp, "both radii must be > 0");
      smallest = std::min({smallest, s.radius_from, s.radius_to});
      g.skeleton.push_back(s);
    }
    g.mesh_size_m = smallest / 4;
    if (const auto size = check(
            ctx, optional_number(ctx, v, "mesh_size_m", path), child(path, "mesh_size_m"),
            [](double x) { return x > 0; }, "> 0"))
      g.mesh_size_m = *size;
  } else {
    fail(ctx, child(path, "type"), "must be \"box\", \"mesh\" or \"skeleton\", got " + show(type));
  }
  return g;
}

FiberField parse_fibers(const Context& ctx, const json& v, const std::string& path,
                        const Geometry& geometry) {
  require_object(ctx, v, path);
  const std::string type = as_string(ctx, require_key(ctx, v, "type", path), child(path, "type"));
  FiberField f;
  if (type == "skeleton") {
    reject_unknown_keys(ctx, v, path, {"type"});
    if (geometry.type != Geometry::Type::skeleton)
      fail(ctx, child(path, "type"), "\"skeleton\" needs geometry.type \"skeleton\"");
    f.type = FiberField::Type::skeleton;
    f.skeleton = geometry.skeleton;
    return f;
  }
  auto direction = [&](const char* key) {
    return as_direction(ctx, require_key(ctx, v, key, path), child(path, key));
  };
  if (type == "arc") {
    // Grain along circles about an axis (FiberField::frame_at); degenerate only on the axis
    // itself, which fem_reference reports where it evaluates the frame.
    reject_unknown_keys(ctx, v, path, {"type", "center", "axis"});
    f.type = FiberField::Type::arc;
    f.center = as_vector3(ctx, require_key(ctx, v, "center", path), child(path, "center"));
    f.axis = direction("axis");
    return f;
  }
  if (type == "file") {
    reject_unknown_keys(ctx, v, path, {"type", "file", "scale", "R"});
    f.type = FiberField::Type::file;
    f.file = input_file(ctx, v, path);
    FibreFileOptions options;
    if (const auto scale = check(
            ctx, optional_number(ctx, v, "scale", path), child(path, "scale"),
            [](double x) { return x > 0; }, "> 0"))
      options.scale = *scale;
    if (v.contains("R")) options.radial_reference = direction("R");
    f.samples = read_fibre_file(f.file, options, ctx.file + ": " + child(path, "file") + ": ");
    return f;
  }
  if (type != "uniform")
    fail(ctx, child(path, "type"),
         "must be \"uniform\", \"arc\", \"skeleton\" or \"file\", got " + show(type));
  reject_unknown_keys(ctx, v, path, {"type", "L", "R"});
  f.L = direction("L");
  f.R = direction("R");
  const double c = f.L.dot(f.R);
  if (std::abs(c) > k_fiber_orthogonality_tol)
    fail(ctx, child(path, "R"),
         "must be perpendicular to L (|L.R| = " + show(std::abs(c)) + " after normalisation, " +
             "tolerance 1e-06)");
  // Remove the residual (<= 1e-6) so that frame_at() is exactly a rotation.
  f.R = (f.R - c * f.L).normalized();
  f.T = f.L.cross(f.R);
  return f;
}

/// The material constants a scene may set, with where each lives in Material.
struct MaterialKey {
  const char* name;
  double Material::*direct;
  double OrthotropicElasticity::*elastic;
  double Strengths::*strength;
  double FractureEnergies::*fracture;
};
double& field(Material& m, const MaterialKey& k) {
  if (k.direct) return m.*(k.direct);
  if (k.elastic) return m.elastic.*(k.elastic);
  if (k.strength) return m.strength.*(k.strength);
  return m.fracture.*(k.fracture);
}
constexpr MaterialKey k_material_keys[] = {
    {"density", &Material::density, nullptr, nullptr, nullptr},
    {"E_L", nullptr, &OrthotropicElasticity::E_L, nullptr, nullptr},
    {"E_R", nullptr, &OrthotropicElasticity::E_R, nullptr, nullptr},
    {"E_T", nullptr, &OrthotropicElasticity::E_T, nullptr, nullptr},
    {"G_LR", nullptr, &OrthotropicElasticity::G_LR, nullptr, nullptr},
    {"G_LT", nullptr, &OrthotropicElasticity::G_LT, nullptr, nullptr},
    {"G_RT", nullptr, &OrthotropicElasticity::G_RT, nullptr, nullptr},
    {"nu_LR", nullptr, &OrthotropicElasticity::nu_LR, nullptr, nullptr},
    {"nu_LT", nullptr, &OrthotropicElasticity::nu_LT, nullptr, nullptr},
    {"nu_RT", nullptr, &OrthotropicElasticity::nu_RT, nullptr, nullptr},
    {"f_t0", nullptr, nullptr, &Strengths::f_t0, nullptr},
    {"f_c0", nullptr, nullptr, &Strengths::f_c0, nullptr},
    {"f_t90", nullptr, nullptr, &Strengths::f_t90, nullptr},
    {"f_c90", nullptr, nullptr, &Strengths::f_c90, nullptr},
    {"f_vLR", nullptr, nullptr, &Strengths::f_vLR, nullptr},
    {"f_vLT", nullptr, nullptr, &Strengths::f_vLT, nullptr},
    {"f_vRT", nullptr, nullptr, &Strengths::f_vRT, nullptr},
    {"G_f0", nullptr, nullptr, nullptr, &FractureEnergies::G_f0},
    {"G_f90", nullptr, nullptr, nullptr, &FractureEnergies::G_f90},
};

/// {"preset": name, <overrides>...} or every constant explicitly (name "custom"). Both methods
/// need the strengths and fracture energies, so without a preset they are required as well.
Material parse_material(const Context& ctx, const json& v, const std::string& path) {
  require_object(ctx, v, path);
  for (const auto& [key, value] : v.items()) {
    bool known = key == "preset";
    for (const auto& k : k_material_keys) known = known || key == k.name;
    if (!known) {
      std::string allowed = "preset";
      for (const auto& k : k_material_keys) allowed += std::string(", ") + k.name;
      fail(ctx, child(path, key), "unknown key (allowed here: " + allowed + ")");
    }
  }

  Material m;
  const json* preset = find(v, "preset");
  if (preset) {
    const std::string name = as_string(ctx, *preset, child(path, "preset"));
    try {
      m = material_preset(name);
    } catch (const std::out_of_range&) {
      std::string known;
      for (const auto& n : material_preset_names()) known += (known.empty() ? "" : ", ") + n;
      fail(ctx, child(path, "preset"), "unknown preset " + show(name) + " (known: " + known + ")");
    }
  } else {
    m.name = "custom";
    m.source = "given in the scene file";
  }

  std::string overridden;
  for (const auto& k : k_material_keys) {
    const json* value = find(v, k.name);
    if (!value) {
      if (!preset)
        fail(ctx, child(path, k.name),
             "missing required key (without \"preset\" every material constant must be given)");
      continue;
    }
    field(m, k) = as_number(ctx, *value, child(path, k.name));
    overridden += (overridden.empty() ? "" : ", ") + std::string(k.name);
  }
  if (preset && !overridden.empty()) m.source += "; overridden in the scene: " + overridden;

  // check_admissible names the key first: "nu_LT: why".
  if (const std::string why = check_admissible(m); !why.empty()) {
    const auto colon = why.find(": ");
    if (colon == std::string::npos) fail(ctx, path, why);
    fail(ctx, child(path, why.substr(0, colon)),
         why.substr(colon + 2) + (preset ? " (preset " + show(m.name) + " plus overrides)" : ""));
  }
  return m;
}

std::string require_name(const Context& ctx, const json& v, const std::string& path,
                         std::map<std::string, std::string>& used) {
  const std::string name_path = child(path, "name");
  const std::string name = as_string(ctx, require_key(ctx, v, "name", path), name_path);
  if (name.empty()) fail(ctx, name_path, "must not be empty");
  auto [it, fresh] = used.emplace(name, name_path);
  if (!fresh) fail(ctx, name_path, "duplicate name " + show(name) + " (also " + it->second + ")");
  return name;
}

const json& require_array(const Context& ctx, const json& v, const std::string& path) {
  if (!v.is_array()) fail(ctx, path, std::string("must be an array, got ") + v.type_name());
  return v;
}

/// A region is either "box" or "physical_group" (a gmsh physical group of a mesh geometry, or of
/// the volume mesh fem_reference generates for a skeleton), exactly one of the two.
void parse_region(const Context& ctx, const json& v, const std::string& path, bool mesh, Box& box,
                  std::string& group) {
  const json* b = find(v, "box");
  const json* g = find(v, "physical_group");
  if (b && g)
    fail(ctx, child(path, "physical_group"), "give either \"box\" or \"physical_group\", not both");
  if (!b && !g) fail(ctx, child(path, "box"), "missing required key (or \"physical_group\")");
  if (b) {
    box = as_box(ctx, *b, child(path, "box"));
    return;
  }
  const std::string gp = child(path, "physical_group");
  group = as_string(ctx, *g, gp);
  if (group.empty()) fail(ctx, gp, "must not be empty");
  if (!mesh)
    fail(ctx, gp,
         "needs geometry.type \"mesh\" or \"skeleton\" (a box geometry has no physical groups)");
}

Support parse_support(const Context& ctx, const json& v, const std::string& path, bool mesh,
                      std::map<std::string, std::string>& used_names) {
  require_object(ctx, v, path);
  Support s;
  const std::string type = as_string(ctx, require_key(ctx, v, "type", path), child(path, "type"));
  if (type == "clamp") {
    reject_unknown_keys(ctx, v, path, {"name", "type", "box", "physical_group"});
    s.type = Support::Type::clamp;
  } else if (type == "roller") {
    reject_unknown_keys(ctx, v, path, {"name", "type", "box", "physical_group", "normal"});
    s.type = Support::Type::roller;
  } else {
    fail(ctx, child(path, "type"), "must be \"clamp\" or \"roller\", got " + show(type));
  }
  s.name = require_name(ctx, v, path, used_names);
  parse_region(ctx, v, path, mesh, s.box, s.physical_group);
  if (s.type == Support::Type::roller) {
    const std::string normal_path = child(path, "normal");
    s.normal = as_direction(ctx, require_key(ctx, v, "normal", path), normal_path);
  }
  return s;
}

Load parse_load(const Context& ctx, const json& v, const std::string& path, bool mesh,
                std::map<std::string, std::string>& used_names) {
  require_object(ctx, v, path);
  reject_unknown_keys(ctx, v, path,
                      {"name", "type", "box", "physical_group", "value", "ramp_s", "components"});
  Load l;
  l.name = require_name(ctx, v, path, used_names);
  const std::string type = as_string(ctx, require_key(ctx, v, "type", path), child(path, "type"));
  if (type == "force")
    l.type = Load::Type::force;
  else if (type == "displacement")
    l.type = Load::Type::displacement;
  else
    fail(ctx, child(path, "type"), "must be \"force\" or \"displacement\", got " + show(type));
  parse_region(ctx, v, path, mesh, l.box, l.physical_group);
  l.value = as_vector3(ctx, require_key(ctx, v, "value", path), child(path, "value"));
  l.ramp_s = check(
                 ctx, optional_number(ctx, v, "ramp_s", path), child(path, "ramp_s"),
                 [](double x) { return x >= 0; }, ">= 0")
                 .value_or(0.0);
  if (const json* c = find(v, "components")) {
    const std::string c_path = child(path, "components");
    if (l.type != Load::Type::displacement)
      fail(ctx, c_path,
           "only a \"displacement\" load prescribes chosen components (a force load acts in all "
           "three)");
    if (!c->is_array() || c->size() != 3)
      fail(ctx, c_path,
           "must be an array of 3 booleans (x, y, z), got " +
               (c->is_array() ? "an array of " + std::to_string(c->size())
                              : std::string(c->type_name())));
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(*c)[i].is_boolean())
        fail(ctx, index(c_path, i),
             std::string("must be true or false, got ") + (*c)[i].type_name());
      l.components[i] = (*c)[i].get<bool>();
    }
    if (std::none_of(l.components.begin(), l.components.end(), [](bool b) { return b; }))
      fail(ctx, c_path, "must prescribe at least one component (all three are false)");
  }
  return l;
}

bool is_positive(double x) { return x > 0; }
bool is_non_negative(double x) { return x >= 0; }
bool is_at_least_one(int n) { return n >= 1; }

PbdSection parse_pbd(const Context& ctx, const json& v, const std::string& path) {
  require_object(ctx, v, path);
  if (find(v, "damping"))
    fail(ctx, child(path, "damping"),
         "is now damping_per_s, a rate c in 1/s with velocities decaying as exp(-c t); a fraction "
         "d removed per millisecond is c = -ln(1 - d) / 0.001 s");
  reject_unknown_keys(
      ctx, v, path,
      {"preset", "spacing_m", "dt_s", "substeps", "iterations", "damping_per_s", "jitter", "seed",
       "rest_tolerance", "solver", "mode", "tolerance", "voronoi_mesh", "fracture"});
  PbdSection p;
  if (const json* preset = find(v, "preset")) {
    p.preset = as_string(ctx, *preset, child(path, "preset"));
    if (*p.preset != "interactive" && *p.preset != "reference")
      fail(ctx, child(path, "preset"),
           "must be \"interactive\" or \"reference\", got " + show(*p.preset));
  }
  auto number = [&](const char* key, bool (*ok)(double), const char* rule) {
    return check(ctx, optional_number(ctx, v, key, path), child(path, key), ok, rule);
  };
  auto integer = [&](const char* key, bool (*ok)(int), const char* rule) {
    return check(ctx, optional_integer(ctx, v, key, path), child(path, key), ok, rule);
  };
  p.spacing_m = number("spacing_m", is_positive, "> 0");
  p.dt_s = number("dt_s", is_positive, "> 0");
  p.substeps = integer("substeps", is_at_least_one, ">= 1");
  p.iterations = integer("iterations", is_at_least_one, ">= 1");
  p.damping_per_s = number("damping_per_s", is_non_negative, ">= 0");
  p.jitter = number(
      "jitter", [](double x) { return x >= 0 && x < 0.5; }, "in [0, 0.5)");
  p.rest_tolerance = number("rest_tolerance", is_positive, "> 0");
  p.seed = integer(
      "seed", [](int x) { return x >= 0; }, ">= 0");
  auto choice = [&](const char* key, const char* a, const char* b) -> std::optional<std::string> {
    const json* x = find(v, key);
    if (!x) return std::nullopt;
    std::string value = as_string(ctx, *x, child(path, key));
    if (value != a && value != b)
      fail(ctx, child(path, key),
           std::string("must be \"") + a + "\" or \"" + b + "\", got " + show(value));
    return value;
  };
  p.solver = choice("solver", "global", "gauss-seidel");
  p.mode = choice("mode", "dynamic", "static");
  p.tolerance = number(
      "tolerance", [](double x) { return x > 0 && x < 1; }, "in (0, 1)");
  auto boolean = [&](const char* key) -> std::optional<bool> {
    const json* x = find(v, key);
    if (!x) return std::nullopt;
    if (!x->is_boolean())
      fail(ctx, child(path, key), std::string("must be true or false, got ") + x->type_name());
    return x->get<bool>();
  };
  p.voronoi_mesh = boolean("voronoi_mesh");
  p.fracture = boolean("fracture");
  return p;
}

/// FE numerics. To add a key: a member in FemSection, its name in the allowed list, one line
/// below, and a row in SCENE_SCHEMA.md.
FemSection parse_fem(const Context& ctx, const json& v, const std::string& path,
                     const std::vector<Load>& loads) {
  require_object(ctx, v, path);
  reject_unknown_keys(
      ctx, v, path,
      {"degree", "cells_per_m", "load_steps", "viscosity_s", "tangent", "damage_integration",
       "damage_step", "linear_solver", "damage", "elastic_regions", "end_of_test"});
  FemSection f;
  f.degree = check(
      ctx, optional_integer(ctx, v, "degree", path), child(path, "degree"),
      [](int d) { return d >= 1 && d <= 4; }, "in 1..4");
  f.cells_per_m = check(ctx, optional_number(ctx, v, "cells_per_m", path),
                        child(path, "cells_per_m"), is_positive, "> 0");
  f.load_steps = check(ctx, optional_integer(ctx, v, "load_steps", path), child(path, "load_steps"),
                       is_at_least_one, ">= 1");
  f.viscosity_s = check(ctx, optional_number(ctx, v, "viscosity_s", path),
                        child(path, "viscosity_s"), is_non_negative, ">= 0");
  if (v.contains("tangent")) {
    f.tangent = as_string(ctx, v.at("tangent"), child(path, "tangent"));
    if (*f.tangent != "secant" && *f.tangent != "consistent")
      fail(ctx, child(path, "tangent"),
           "must be \"secant\" or \"consistent\", got " + show(*f.tangent));
  }
  if (v.contains("damage_integration")) {
    const std::string key = child(path, "damage_integration");
    f.damage_integration = as_string(ctx, v.at("damage_integration"), key);
    if (*f.damage_integration != "implicit" && *f.damage_integration != "impl-ex")
      fail(ctx, key, "must be \"implicit\" or \"impl-ex\", got " + show(*f.damage_integration));
  }
  f.damage_step = check(
      ctx, optional_number(ctx, v, "damage_step", path), child(path, "damage_step"),
      [](double x) { return x > 0 && x <= 1; }, "in (0, 1]");
  if (v.contains("damage")) {
    const json& d = v.at("damage");
    if (!d.is_boolean())
      fail(ctx, child(path, "damage"), std::string("must be true or false, got ") + d.type_name());
    f.damage = d.get<bool>();
  }
  if (v.contains("linear_solver")) {
    const std::string key = child(path, "linear_solver");
    f.linear_solver = as_string(ctx, v.at("linear_solver"), key);
    if (*f.linear_solver != "amg" && *f.linear_solver != "matrix_free")
      fail(ctx, key, "must be \"amg\" or \"matrix_free\", got \"" + *f.linear_solver + "\"");
  }
  if (const json* regions = find(v, "elastic_regions")) {
    const std::string list_path = child(path, "elastic_regions");
    if (!regions->is_array())
      fail(ctx, list_path, std::string("must be an array of boxes, got ") + regions->type_name());
    for (std::size_t k = 0; k < regions->size(); ++k)
      f.elastic_regions.push_back(as_box(ctx, (*regions)[k], index(list_path, k)));
  }
  if (const json* end = find(v, "end_of_test")) {
    const std::string end_path = child(path, "end_of_test");
    require_object(ctx, *end, end_path);
    reject_unknown_keys(ctx, *end, end_path, {"load", "force_below_peak"});
    EndOfTest e;
    e.load = as_string(ctx, require_key(ctx, *end, "load", end_path), child(end_path, "load"));
    const auto is_displacement = [&](const Load& l) {
      return l.name == e.load && l.type == Load::Type::displacement;
    };
    if (std::none_of(loads.begin(), loads.end(), is_displacement))
      fail(ctx, child(end_path, "load"), "no displacement load is named " + show(e.load));
    e.force_below_peak = require_number(ctx, *end, "force_below_peak", end_path);
    if (!(e.force_below_peak > 0 && e.force_below_peak < 1))
      fail(ctx, child(end_path, "force_below_peak"),
           "must be in (0, 1), got " + show(e.force_below_peak));
    f.end_of_test = e;
  }
  return f;
}

// ---------------------------------------------------------------------------------------------
// Text to DOM

/// nlohmann keeps the last of two equal keys without a word; a repeated key is as much a typo as
/// an unknown one, so the parse callback tracks the keys of every open object and rejects repeats.
class DuplicateKeyGuard {
 public:
  explicit DuplicateKeyGuard(const Context& ctx) : m_ctx(ctx) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        m_frames.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        Frame& top = m_frames.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) fail(m_ctx, path(), "duplicate key");
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        m_frames.pop_back();
        [[fallthrough]];
      case json::parse_event_t::value:
        if (!m_frames.empty() && m_frames.back().is_array) ++m_frames.back().next_index;
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool is_array;
    std::size_t next_index;
    std::set<std::string> keys;
    std::string key;
  };
  std::string path() const {
    std::string p;
    for (const Frame& f : m_frames) p = f.is_array ? index(p, f.next_index) : child(p, f.key);
    return p;
  }
  const Context& m_ctx;
  std::vector<Frame> m_frames;
};

/// nlohmann's what() without its "[json.exception.xxx.nnn] " prefix.
std::string without_id(const std::string& what) {
  const auto pos = what.find("] ");
  return pos == std::string::npos ? what : what.substr(pos + 2);
}

json parse_json(const Context& ctx, const std::string& text) {
  try {
    return json::parse(text, DuplicateKeyGuard(ctx));
  } catch (const json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line L, column C: ..."; keep the
    // part from "parse error" on, which names the line and column.
    fail(ctx, "(json)",
         "invalid JSON: " + without_id(e.what()) + " (byte " + std::to_string(e.byte) + ")");
  } catch (const json::exception& e) {
    // e.g. out_of_range.406 "number overflow parsing '1e999'": JSON has no inf, and a literal
    // that overflows a double is refused here rather than becoming one.
    fail(ctx, "(json)", "invalid JSON: " + without_id(e.what()));
  }
}

}  // namespace

// -----------------------------------------------------------------------------------------------

Scene parse_scene(const std::string& text, const std::filesystem::path& file) {
  const Context ctx{file.string(), file.parent_path()};
  const json doc = parse_json(ctx, text);
  if (!doc.is_object())
    fail(ctx, "(top level)", std::string("must be an object, got ") + doc.type_name());
  reject_unknown_keys(ctx, doc, "",
                      {"name", "geometry", "fibers", "material", "supports", "loads", "gravity",
                       "ground", "end_time_s", "pbd", "fem"});

  Scene s;
  s.file = file;
  s.name = as_string(ctx, require_key(ctx, doc, "name", ""), "name");
  if (s.name.empty()) fail(ctx, "name", "must not be empty");
  s.geometry = parse_geometry(ctx, require_key(ctx, doc, "geometry", ""), "geometry");
  s.fibers = parse_fibers(ctx, require_key(ctx, doc, "fibers", ""), "fibers", s.geometry);
  s.material = parse_material(ctx, require_key(ctx, doc, "material", ""), "material");

  // Regions by physical group: a mesh file's groups, or those of a skeleton's generated mesh.
  const bool mesh =
      s.geometry.type == Geometry::Type::mesh || s.geometry.type == Geometry::Type::skeleton;
  std::map<std::string, std::string> names;  // name -> key path of its first use
  if (const json* supports = find(doc, "supports")) {
    require_array(ctx, *supports, "supports");
    for (std::size_t i = 0; i < supports->size(); ++i)
      s.supports.push_back(parse_support(ctx, (*supports)[i], index("supports", i), mesh, names));
  }
  if (const json* loads = find(doc, "loads")) {
    require_array(ctx, *loads, "loads");
    for (std::size_t i = 0; i < loads->size(); ++i)
      s.loads.push_back(parse_load(ctx, (*loads)[i], index("loads", i), mesh, names));
  }
  if (const json* g = find(doc, "gravity")) s.gravity = as_vector3(ctx, *g, "gravity");
  if (const json* g = find(doc, "ground")) {
    if (!g->is_object())
      fail(ctx, "ground", std::string("must be an object, got ") + g->type_name());
    reject_unknown_keys(ctx, *g, "ground", {"normal", "offset_m"});
    Ground ground;
    ground.normal = as_direction(ctx, require_key(ctx, *g, "normal", "ground"), "ground.normal");
    ground.offset_m = require_number(ctx, *g, "offset_m", "ground");
    s.ground = ground;
  }
  s.end_time_s = positive(ctx, require_number(ctx, doc, "end_time_s", ""), "end_time_s");
  if (const json* pbd = find(doc, "pbd")) s.pbd = parse_pbd(ctx, *pbd, "pbd");
  if (const json* fem = find(doc, "fem")) s.fem = parse_fem(ctx, *fem, "fem", s.loads);
  return s;
}

Scene load_scene(const std::filesystem::path& file) {
  const Context ctx{file.string(), file.parent_path()};
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(ctx, "(file)", "no such file");
  if (fs::is_directory(file, ec)) fail(ctx, "(file)", "is a directory, not a scene file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(ctx, "(file)", "cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(ctx, "(file)", "read error");
  return parse_scene(text.str(), file);
}

}  // namespace wood
