#include "pbdwood/prep/lattice_builder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>
#include <unordered_map>

#include "pbdwood/prep/colouring.hpp"
#include "pbdwood/prep/stiffness_mapping.hpp"

namespace pbdwood {

namespace {

using Key = std::tuple<int, int, int>;

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    const auto [a, b, c] = k;
    return (static_cast<std::size_t>(a) * 73856093u) ^ (static_cast<std::size_t>(b) * 19349663u) ^
           (static_cast<std::size_t>(c) * 83492791u);
  }
};

std::string region_key(const char* list, std::size_t i) {
  return std::string(list) + "[" + std::to_string(i) + "].box";
}

/// Quaternion of the fibre frame as an edge frame: d1 = R, d2 = T, d3 = L (right-handed since
/// R x T = L).
Eigen::Quaterniond edge_frame(const Eigen::Matrix3d& fibre_frame) {
  Eigen::Matrix3d D;
  D << fibre_frame.col(1), fibre_frame.col(2), fibre_frame.col(0);
  return Eigen::Quaterniond(D).normalized();
}

/// Saint-Venant torsion constant of an a x b rectangle, a >= b (Roark's Formulas for Stress and
/// Strain, 7th ed., Table 10.7 case 4): J = a b^3 [1/3 - 0.21 (b/a)(1 - b^4 / (12 a^4))].
double rectangle_torsion_constant(double a, double b) {
  if (a < b) std::swap(a, b);
  return a * b * b * b * (1.0 / 3.0 - 0.21 * (b / a) * (1.0 - std::pow(b / a, 4) / 12.0));
}

void build_groups(Model& model, const Eigen::Matrix3Xi& index) {
  Particles& p = model.particles;
  ShapeMatchingGroups& G = model.groups;
  const int n = p.size();
  std::unordered_map<Key, int, KeyHash> at;
  at.reserve(2 * n);
  for (int i = 0; i < n; ++i) at[{index(0, i), index(1, i), index(2, i)}] = i;

  std::vector<std::vector<int>> member_lists(n);
  for (int i = 0; i < n; ++i) {
    auto& list = member_lists[i];
    list.push_back(i);
    // Face and edge neighbours: |d|^2 <= 2 in lattice cells (18 in the interior; 19 members).
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int d2 = dx * dx + dy * dy + dz * dz;
          if (d2 == 0 || d2 > 2) continue;
          auto it = at.find({index(0, i) + dx, index(1, i) + dy, index(2, i) + dz});
          if (it != at.end()) list.push_back(it->second);
        }
  }

  // Colour groups by shared particles (greedy, in index order), then store them colour after
  // colour. The 27 classes of (i, j, k) mod 3 would also be conflict-free colours, all of one
  // size, where this gives 30-36 with a tail of small ones; they were tried and dropped: with them
  // the Gauss-Seidel sweep converges more slowly (interactive preset 15.8 instead of 14.3 times
  // the Timoshenko deflection; reference preset 0.28 % instead of 0.10 % from its doubled-
  // iterations value), for about 10 % on the 106 k substep on 2 threads.
  const auto colours = greedy_colouring(n, n, [&](int g, std::vector<int>& out) {
    out.insert(out.end(), member_lists[g].begin(), member_lists[g].end());
  });
  std::vector<int> order;
  colour_order(colours, order, G.colour_offsets);
  // Within a colour the groups stay in particle index order (the lattice's major axis), so that
  // the static schedule gives each thread the same slab of the body in every colour: a thread
  // then mostly reads what it wrote itself. Two threads on interleaved groups spent 3 times as
  // long per batch as one (each member's cache lines moved between the cores at every colour).
  // Only within runs of kSortRun groups, largest groups first, so that the batched kernel's
  // batches of consecutive groups pad few dummy members (a batch costs as much as its largest).
  constexpr int kSortRun = 16;
  for (std::size_t c = 0; c + 1 < G.colour_offsets.size(); ++c)
    for (int b = G.colour_offsets[c]; b < G.colour_offsets[c + 1]; b += kSortRun)
      std::stable_sort(
          order.begin() + b, order.begin() + std::min(b + kSortRun, G.colour_offsets[c + 1]),
          [&](int u, int v) { return member_lists[u].size() > member_lists[v].size(); });
  G.offsets.assign(1, 0);
  G.members.clear();
  G.centre.clear();
  for (int g : order) {
    G.members.insert(G.members.end(), member_lists[g].begin(), member_lists[g].end());
    G.offsets.push_back(static_cast<int>(G.members.size()));
    G.centre.push_back(g);
  }
  G.ends.assign(G.offsets.begin() + 1, G.offsets.end());
  const int ng = G.size();
  G.rest_centroid.setZero(3, ng);
  layout_multipliers(G);
  G.kappa.setZero(3, ng);
  G.rest_frame.assign(ng, Eigen::Quaterniond::Identity());
  G.rest_moment_inv.assign(ng, Eigen::Matrix3d::Identity());
  G.rotation.assign(ng, Eigen::Quaterniond::Identity());
}

}  // namespace

void finish_model(Model& model, const Eigen::Matrix3Xi& lattice_index,
                  const std::vector<std::vector<int>>& rod_chains, ModelParts parts) {
  Particles& p = model.particles;
  const wood::OrthotropicElasticity& el = model.material.elastic;
  model.split = default_stiffness_split(el);
  const StiffnessSplit& split = model.split;
  const double rho = model.material.density;
  const Eigen::Vector3d h = model.cell_size;  // along L, R, T
  const double cell_volume = h.prod();

  // The fibre frame at rest (uniform fields today; curved fields come with preprocessing).
  const Eigen::Matrix3d frame0 = model.fibre_frame.toRotationMatrix();

  if (parts.groups) {
    build_groups(model, lattice_index);
    ShapeMatchingGroups& G = model.groups;
    for (int g = 0; g < G.size(); ++g) {
      const Eigen::Matrix3d S = set_group_rest_state(G, p.rest_x, p.mass, g);
      G.rest_frame[g] = model.fibre_frame;
      // kappa_a = k_a m / (rho s), s = trace(S)/3 (see prep/stiffness_mapping.hpp). m is the mass
      // of the particle the group stands for.
      const double s = S.trace() / 3.0;
      const double m_g = p.mass[G.centre[g]];
      G.kappa.col(g) = s > 0 ? Eigen::Vector3d(split.shape_matching_moduli * m_g / (rho * s))
                             : Eigen::Vector3d::Zero();
    }
  }

  // Rods: segments between consecutive particles of every chain.
  RodSet& rods = model.rods;
  const double A = h[1] * h[2];
  const double I_R = h[1] * std::pow(h[2], 3) / 12.0;  // bending about d1 = R
  const double I_T = h[2] * std::pow(h[1], 3) / 12.0;  // bending about d2 = T
  const double J = rectangle_torsion_constant(h[1], h[2]);
  const double E = split.rod_modulus, Gt = split.rod_shear_modulus;
  // Each coupling ties one particle to one edge; a particle has two edges, so each carries half.
  const double k_couple = split.coupling_fraction * el.G_LT * cell_volume / 2.0;
  const Eigen::Quaterniond q_edge = edge_frame(frame0);
  const double edge_inertia = rho * h[0] * (I_R + I_T) / 2.0;  // rho l I of the section

  auto add_bend_twist = [&](int e0, int e1, double voronoi_length) {
    BendTwistConstraint bt;
    bt.e0 = e0;
    bt.e1 = e1;
    const Eigen::Quaterniond d = rods.edges.rest_q[e0].conjugate() * rods.edges.rest_q[e1];
    bt.rest_darboux = d.w() >= 0 ? d.vec() : Eigen::Vector3d(-d.vec());
    bt.compliance = Eigen::Vector3d(voronoi_length / (4 * E * I_R), voronoi_length / (4 * E * I_T),
                                    voronoi_length / (4 * Gt * J));
    rods.bend_twist.push_back(bt);
  };

  using Item = RodChainItem;
  auto ss_item = [&]() {
    return Item{Item::Kind::stretch_shear, static_cast<int>(rods.stretch_shear.size()) - 1};
  };
  auto bt_item = [&]() {
    return Item{Item::Kind::bend_twist, static_cast<int>(rods.bend_twist.size()) - 1};
  };
  for (const auto& chain : rod_chains) {
    if (chain.size() < 2) continue;
    Rod rod{static_cast<int>(rods.chain.size()), static_cast<int>(chain.size())};
    rods.chain.insert(rods.chain.end(), chain.begin(), chain.end());
    rods.rods.push_back(rod);
    int prev_edge = -1;
    double prev_length = 0;
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const int a = chain[k], b = chain[k + 1];
      const Eigen::Vector3d segment = p.rest_x.col(b) - p.rest_x.col(a);
      const double l = segment.norm();
      const bool fixed = p.inv_mass[a] == 0 && p.inv_mass[b] == 0;
      // The edge's rest frame has d3 along its rest segment (stretch-shear rest state,
      // Kugelstadt and Schoemer 2016 eq. 26): the fibre frame, turned by the smallest rotation
      // from L onto the segment (the identity on a regular lattice, not on a jittered one).
      const Eigen::Quaterniond q_rest =
          (Eigen::Quaterniond::FromTwoVectors(frame0.col(0), segment) * q_edge).normalized();
      const int e = rods.edges.add(q_rest, edge_inertia, fixed);
      StretchShearConstraint ss;
      ss.p0 = a;
      ss.p1 = b;
      ss.edge = e;
      ss.rest_length = l;
      // Stretch with the rod modulus; shear as stiff as stretch, so that edge frames follow their
      // segments (the matrix's shear is the shape matching's; see stiffness_mapping.hpp).
      ss.compliance = Eigen::Vector3d::Constant(1.0 / (l * E * A));
      rods.stretch_shear.push_back(ss);
      const Item ss_here = ss_item();
      for (int particle : {a, b}) {
        if (!parts.coupling) break;
        CouplingConstraint c;
        c.particle = particle;
        c.edge = e;
        c.rest_relative = q_rest;  // the particle's rest orientation is the identity
        c.compliance = 1.0 / k_couple;
        rods.coupling.push_back(c);
      }
      if (prev_edge >= 0) {
        add_bend_twist(prev_edge, e, 0.5 * (prev_length + l));
        rods.items.push_back(bt_item());
      }
      // A clamped end holds the rod's orientation: a fixed ghost frame at the end particle with
      // the half-segment Voronoi length (midpoint rule; tip error O(1/N^2)).
      if (k == 0 && p.inv_mass[a] == 0 && !fixed) {
        const int ghost = rods.edges.add(q_rest, edge_inertia, true);
        add_bend_twist(ghost, e, 0.5 * l);
        rods.items.push_back(bt_item());
      }
      rods.items.push_back(ss_here);
      if (k + 2 == chain.size() && p.inv_mass[b] == 0 && !fixed) {
        const int ghost = rods.edges.add(q_rest, edge_inertia, true);
        add_bend_twist(e, ghost, 0.5 * l);
        rods.items.push_back(bt_item());
      }
      prev_edge = e;
      prev_length = l;
    }
    rods.item_offsets.push_back(static_cast<int>(rods.items.size()));
  }

  // Colour and reorder each constraint array. Dof ids: particles [0, N), edges [N, N + E).
  const int n = p.size(), ne = rods.edges.size();
  // Returns where each constraint went (new index of old index k).
  auto reorder = [&](auto& array, std::vector<int>& offsets, auto touched) {
    const auto colours = greedy_colouring(static_cast<int>(array.size()), n + ne, touched);
    std::vector<int> order;
    colour_order(colours, order, offsets);
    std::remove_reference_t<decltype(array)> sorted;
    sorted.reserve(array.size());
    std::vector<int> moved_to(array.size());
    for (int k : order) {
      moved_to[k] = static_cast<int>(sorted.size());
      sorted.push_back(array[k]);
    }
    array.swap(sorted);
    return moved_to;
  };
  const std::vector<int> ss_moved =
      reorder(rods.stretch_shear, rods.ss_colours, [&](int k, std::vector<int>& out) {
        const auto& c = rods.stretch_shear[k];
        out.insert(out.end(), {c.p0, c.p1, n + c.edge});
      });
  const std::vector<int> bt_moved =
      reorder(rods.bend_twist, rods.bt_colours, [&](int k, std::vector<int>& out) {
        const auto& c = rods.bend_twist[k];
        out.insert(out.end(), {n + c.e0, n + c.e1});
      });
  reorder(rods.coupling, rods.c_colours, [&](int k, std::vector<int>& out) {
    const auto& c = rods.coupling[k];
    out.insert(out.end(), {c.particle, n + c.edge});
  });
  for (RodChainItem& item : rods.items)
    item.index = item.kind == RodChainItem::Kind::stretch_shear ? ss_moved[item.index]
                                                                : bt_moved[item.index];
  rods.lambda_ss.setZero(3, rods.stretch_shear.size());
  rods.lambda_bt.setZero(3, rods.bend_twist.size());
  rods.lambda_c.setZero(3, rods.coupling.size());

  // The arrays grown by push_back keep up to half their capacity unused; the model is built once.
  ShapeMatchingGroups& G = model.groups;
  for (auto* v : {&G.offsets, &G.members, &G.centre, &G.colour_offsets, &rods.chain,
                  &rods.item_offsets, &rods.ss_colours, &rods.bt_colours, &rods.c_colours})
    v->shrink_to_fit();
  for (auto* v : {&rods.edges.rest_q, &rods.edges.q, &rods.edges.q_prev}) v->shrink_to_fit();
  rods.edges.fixed.shrink_to_fit();
  rods.edges.cut.shrink_to_fit();
  rods.rods.shrink_to_fit();
  rods.items.shrink_to_fit();
}

Model build_lattice_model(const wood::Scene& scene, const Numerics& numerics) {
  const std::string file = scene.file.string();
  // Regions by gmsh physical group and non-uniform grain need mesh filling, which the lattice
  // cannot do: refuse them here rather than fill a box with the wrong regions or grain.
  for (std::size_t s = 0; s < scene.supports.size(); ++s)
    if (!scene.supports[s].physical_group.empty())
      throw wood::SceneError(file + ": supports[" + std::to_string(s) +
                             "].physical_group: pbdwood selects regions by box only until the "
                             "mesh preprocessing lands");
  for (std::size_t l = 0; l < scene.loads.size(); ++l)
    if (!scene.loads[l].physical_group.empty())
      throw wood::SceneError(file + ": loads[" + std::to_string(l) +
                             "].physical_group: pbdwood selects regions by box only until the "
                             "mesh preprocessing lands");
  if (scene.fibers.type != wood::FiberField::Type::uniform)
    throw wood::SceneError(file +
                           ": fibers.type: pbdwood supports only uniform fibres until the "
                           "preprocessing of non-uniform grain lands");
  if (scene.geometry.type != wood::Geometry::Type::box)
    throw wood::SceneError(file +
                           ": geometry.type: pbdwood fills only boxes until the mesh "
                           "preprocessing lands");
  Model model;
  model.material = scene.material;
  model.gravity = scene.gravity;
  if (scene.ground) {
    model.ground.enabled = true;
    model.ground.normal = scene.ground->normal;
    model.ground.offset = scene.ground->offset_m;
  }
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

  std::mt19937_64 rng(12345);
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

  // Handles. A particle belongs to a region when its rest position lies in the box.
  auto select = [&](const wood::Box& b, const std::string& key) {
    std::vector<int> sel;
    for (int i = 0; i < n; ++i)
      if (b.contains(p.rest_x.col(i))) sel.push_back(i);
    if (sel.empty())
      throw wood::SceneError(file + ": " + key + ": the region selects no particle at spacing " +
                             std::to_string(numerics.spacing_m) + " m");
    return sel;
  };
  for (std::size_t s = 0; s < scene.supports.size(); ++s) {
    const wood::Support& support = scene.supports[s];
    Handle hd;
    hd.name = support.name;
    hd.kind =
        support.type == wood::Support::Type::roller ? Handle::Kind::roller : Handle::Kind::clamp;
    hd.normal = support.normal;  // unit, checked by the scene reader
    hd.particles = select(support.box, region_key("supports", s));
    model.handles.push_back(hd);
  }
  for (std::size_t l = 0; l < scene.loads.size(); ++l) {
    const wood::Load& load = scene.loads[l];
    Handle hd;
    hd.name = load.name;
    hd.kind =
        load.type == wood::Load::Type::force ? Handle::Kind::force : Handle::Kind::displacement;
    hd.particles = select(load.box, region_key("loads", l));
    hd.value = load.value;
    hd.components = load.components;
    hd.ramp_s = load.ramp_s;
    model.handles.push_back(hd);
  }
  for (const Handle& hd : model.handles)
    if (hd.kinematic())
      for (int i : hd.particles) p.inv_mass[i] = p.inv_inertia[i] = 0.0;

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
