#include "pbdwood/prep/lattice_builder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "pbdwood/prep/scene_handles.hpp"

namespace pbdwood {

Model build_lattice_model(const wood::Scene& scene, const Numerics& numerics) {
  const std::string file = scene.file.string();
  // Non-uniform grain and mesh geometry are filled by mesh/sampled_model.hpp, not here.
  if (scene.fibers.type != wood::FiberField::Type::uniform ||
      scene.geometry.type != wood::Geometry::Type::box)
    throw wood::SceneError(file +
                           ": geometry: the lattice fills only boxes with uniform grain; this "
                           "scene needs build_sampled_model (pbdwood/mesh/sampled_model.hpp)");
  Model model = scene_model_base(scene);
  const Eigen::Matrix3d F = scene.fibers.frame_at(Eigen::Vector3d::Zero());
  const Eigen::Vector3d size = scene.geometry.size;

  // Extent of the box in fibre coordinates s = F^T x, over its eight corners.
  Eigen::Vector3d smin = Eigen::Vector3d::Constant(1e300), smax = -smin;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) * size.x(), ((c >> 1) & 1) * size.y(),
                                 ((c >> 2) & 1) * size.z());
    const Eigen::Vector3d s = F.transpose() * corner;
    smin = smin.cwiseMin(s);
    smax = smax.cwiseMax(s);
  }
  // Cells per fibre axis: the spacing is adjusted so that an aligned box is tiled exactly.
  // The model indexes particles and group members with int: 19 members per site keep below
  // 2^31 up to 1e8 sites.
  constexpr double kMaxSites = 1e8;
  double sites = 1;
  for (int a = 0; a < 3; ++a) sites *= std::max(1.0, (smax[a] - smin[a]) / numerics.spacing_m);
  if (!(sites <= kMaxSites))
    throw wood::SceneError(file + ": pbd.spacing_m: " + std::to_string(numerics.spacing_m) +
                           " m would fill the box with " + std::to_string(sites) +
                           " lattice sites (at most 1e8)");
  Eigen::Vector3i cells;
  Eigen::Vector3d h;
  for (int a = 0; a < 3; ++a) {
    cells[a] = std::max(1, static_cast<int>(std::lround((smax[a] - smin[a]) / numerics.spacing_m)));
    h[a] = (smax[a] - smin[a]) / cells[a];
  }
  model.cell_size = h;
  const double tol = 1e-9 * size.maxCoeff();
  const wood::Box box{Eigen::Vector3d::Constant(-tol), size + Eigen::Vector3d::Constant(tol)};

  std::mt19937_64 rng(numerics.seed);
  std::uniform_real_distribution<double> jitter(-numerics.jitter, numerics.jitter);
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3i> indices;
  for (int i = 0; i < cells[0]; ++i)
    for (int j = 0; j < cells[1]; ++j)
      for (int k = 0; k < cells[2]; ++k) {
        const Eigen::Vector3d s =
            smin + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix().cwiseProduct(h);
        const Eigen::Vector3d x = F * s;
        if (!box.contains(x)) continue;
        if (scene.geometry.removed(x)) continue;  // cutouts: the lattice site is no material
        Eigen::Vector3d offset(jitter(rng), jitter(rng), jitter(rng));
        positions.push_back(x + F * offset.cwiseProduct(h));
        indices.emplace_back(i, j, k);
      }

  const int n = static_cast<int>(positions.size());
  if (n < 2)
    throw wood::SceneError(file + ": pbd.spacing_m: " + std::to_string(numerics.spacing_m) +
                           " m leaves fewer than two particles in the box");
  Particles& p = model.particles;
  p.resize(n);
  const double mass = scene.material.density * h.prod();
  const double radius = 0.5 * std::cbrt(h.prod());
  model.fibre_frame = Eigen::Quaterniond(F).normalized();
  Eigen::Matrix3Xi lattice_index(3, n);
  for (int i = 0; i < n; ++i) {
    p.rest_x.col(i) = p.x.col(i) = p.x_prev.col(i) = positions[i];
    lattice_index.col(i) = indices[i];
    p.mass[i] = mass;
    p.inv_mass[i] = 1.0 / mass;
    p.radius[i] = radius;
    p.inv_inertia[i] = 1.0 / (0.4 * mass * radius * radius);  // solid sphere, 2/5 m r^2
  }

  add_scene_handles(model, scene, numerics.spacing_m);

  // Rods: lattice lines along L, broken where the box has no particle.
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> lines;
  for (int i = 0; i < n; ++i)
    lines[{lattice_index(1, i), lattice_index(2, i)}].push_back({lattice_index(0, i), i});
  std::vector<std::vector<int>> chains;
  for (auto& [key, line] : lines) {
    std::sort(line.begin(), line.end());
    std::vector<int> chain;
    for (std::size_t k = 0; k < line.size(); ++k) {
      if (k > 0 && line[k].first != line[k - 1].first + 1) {
        chains.push_back(chain);
        chain.clear();
      }
      chain.push_back(line[k].second);
    }
    chains.push_back(chain);
  }
  finish_model(model, lattice_index, chains);
  return model;
}

}  // namespace pbdwood
