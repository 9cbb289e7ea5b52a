#include "pbdwood/prep/model_assembly.hpp"

#include <algorithm>
#include <cmath>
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

std::vector<std::vector<int>> lattice_members(const Eigen::Matrix3Xi& index) {
  const int n = static_cast<int>(index.cols());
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

  return member_lists;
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

void build_groups(Model& model, const std::vector<std::vector<int>>& member_lists) {
  Particles& p = model.particles;
  ShapeMatchingGroups& G = model.groups;
  const int n = p.size();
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

/// The shared part of both finish_model overloads: `topology` is null for a lattice.
void assemble(Model& model, const std::vector<std::vector<int>>& members,
              const SampledTopology* sampling, const std::vector<std::vector<int>>& rod_chains,
              ModelParts parts) {
  Particles& p = model.particles;
  const wood::OrthotropicElasticity& el = model.material.elastic;
  model.split = default_stiffness_split(el);
  const StiffnessSplit& split = model.split;
  const double rho = model.material.density;
  const Eigen::Vector3d h = model.cell_size;  // along L, R, T
  const bool sampled = sampling != nullptr;
  const SampledTopology empty;
  const SampledTopology& topology = sampled ? *sampling : empty;
  const Eigen::Matrix3d frame0 = model.fibre_frame.toRotationMatrix();

  if (parts.groups) {
    build_groups(model, members);
    ShapeMatchingGroups& G = model.groups;
    for (int g = 0; g < G.size(); ++g) {
      const Eigen::Matrix3d S = set_group_rest_state(G, p.rest_x, p.mass, g);
      const int c = G.centre[g];
      if (!sampled) {
        G.rest_frame[g] = model.fibre_frame;
        G.kappa.col(g) = isotropic_group_stiffness(split.shape_matching_moduli, S, p.mass[c], rho);
      } else {
        G.rest_frame[g] = topology.fibre_frame[c];
        const Eigen::Matrix3d Q = topology.fibre_frame[c].toRotationMatrix();
        G.kappa.col(g) = per_axis_group_stiffness(split.shape_matching_moduli,
                                                  Q.transpose() * S * Q, p.mass[c], rho);
      }
    }
  }

  // Rods: segments between consecutive particles of every chain.
  RodSet& rods = model.rods;
  const double E = split.rod_modulus, Gt = split.rod_shear_modulus;

  // The section of segment (a, b): the lattice's h_R x h_T, or for a sampling the square whose
  // area is the segment's volume over its length.
  std::vector<double> share;  // per particle: its volume over the total length of its segments
  if (sampled) {
    std::vector<double> length(p.size(), 0.0);
    for (const auto& chain : rod_chains)
      for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
        const double l = (p.rest_x.col(chain[k + 1]) - p.rest_x.col(chain[k])).norm();
        length[chain[k]] += l;
        length[chain[k + 1]] += l;
      }
    share.assign(p.size(), 0.0);
    for (int i = 0; i < p.size(); ++i)
      if (length[i] > 0) share[i] = p.mass[i] / rho / length[i];
  }
  struct Section {
    double A, I_R, I_T, J;  // area, second moments about d1 = R and d2 = T, torsion constant
  };
  auto section = [&](int a, int b) {
    if (!sampled)
      return Section{h[1] * h[2], h[1] * std::pow(h[2], 3) / 12.0, h[2] * std::pow(h[1], 3) / 12.0,
                     rectangle_torsion_constant(h[1], h[2])};
    // A particle's volume V goes to its segments in proportion to their lengths: segment l gets
    // V l / sum(l), area V / sum(l) from each end.
    const double A = share[a] + share[b];
    const double side = std::sqrt(A);
    return Section{A, A * A / 12.0, A * A / 12.0, rectangle_torsion_constant(side, side)};
  };
  // Each coupling ties one particle to one edge. A lattice particle has two edges, each of which
  // carries half of 0.1 G_LT V; a sampled particle splits it among the edges it has.
  std::vector<int> edges_at(p.size(), 0);
  for (const auto& chain : rod_chains)
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      ++edges_at[chain[k]];
      ++edges_at[chain[k + 1]];
    }
  auto coupling_stiffness = [&](int particle) {
    if (!sampled) return split.coupling_fraction * el.G_LT * h.prod() / 2.0;
    return split.coupling_fraction * el.G_LT * (p.mass[particle] / rho) / edges_at[particle];
  };
  auto frame_at = [&](int particle) {
    return sampled ? topology.fibre_frame[particle].toRotationMatrix() : frame0;
  };

  auto add_bend_twist = [&](int e0, int e1, double voronoi_length, const Section& s) {
    BendTwistConstraint bt;
    bt.e0 = e0;
    bt.e1 = e1;
    const Eigen::Quaterniond d = rods.edges.rest_q[e0].conjugate() * rods.edges.rest_q[e1];
    bt.rest_darboux = d.w() >= 0 ? d.vec() : Eigen::Vector3d(-d.vec());
    bt.compliance =
        Eigen::Vector3d(voronoi_length / (4 * E * s.I_R), voronoi_length / (4 * E * s.I_T),
                        voronoi_length / (4 * Gt * s.J));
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
    Section prev_section{};
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const int a = chain[k], b = chain[k + 1];
      const Eigen::Vector3d segment = p.rest_x.col(b) - p.rest_x.col(a);
      const double l = segment.norm();
      const bool fixed = p.inv_mass[a] == 0 && p.inv_mass[b] == 0;
      const Section sec = section(a, b);
      const Eigen::Matrix3d frame = frame_at(a);
      // The edge's rest frame has d3 along its rest segment (stretch-shear rest state,
      // Kugelstadt and Schoemer 2016 eq. 26): the fibre frame, turned by the smallest rotation
      // from L onto the segment (the identity on a regular lattice, not on a jittered one).
      const Eigen::Quaterniond q_rest =
          (Eigen::Quaterniond::FromTwoVectors(frame.col(0), segment) * edge_frame(frame))
              .normalized();
      // rho l I of the section (the lattice's cell length for l)
      const double edge_inertia = rho * (sampled ? l : h[0]) * (sec.I_R + sec.I_T) / 2.0;
      const int e = rods.edges.add(q_rest, edge_inertia, fixed);
      StretchShearConstraint ss;
      ss.p0 = a;
      ss.p1 = b;
      ss.edge = e;
      ss.rest_length = l;
      // Stretch with the rod modulus; shear as stiff as stretch, so that edge frames follow their
      // segments (the matrix's shear is the shape matching's; see stiffness_mapping.hpp).
      ss.compliance = Eigen::Vector3d::Constant(1.0 / (l * E * sec.A));
      rods.stretch_shear.push_back(ss);
      const Item ss_here = ss_item();
      for (int particle : {a, b}) {
        if (!parts.coupling) break;
        CouplingConstraint c;
        c.particle = particle;
        c.edge = e;
        c.rest_relative = q_rest;  // the particle's rest orientation is the identity
        c.compliance = 1.0 / coupling_stiffness(particle);
        rods.coupling.push_back(c);
      }
      if (prev_edge >= 0) {
        add_bend_twist(prev_edge, e, 0.5 * (prev_length + l),
                       Section{0.5 * (prev_section.A + sec.A), 0.5 * (prev_section.I_R + sec.I_R),
                               0.5 * (prev_section.I_T + sec.I_T), 0.5 * (prev_section.J + sec.J)});
        rods.items.push_back(bt_item());
      }
      // A clamped end holds the rod's orientation: a fixed ghost frame at the end particle with
      // the half-segment Voronoi length (midpoint rule; tip error O(1/N^2)).
      if (k == 0 && p.inv_mass[a] == 0 && !fixed) {
        const int ghost = rods.edges.add(q_rest, edge_inertia, true);
        add_bend_twist(ghost, e, 0.5 * l, sec);
        rods.items.push_back(bt_item());
      }
      rods.items.push_back(ss_here);
      if (k + 2 == chain.size() && p.inv_mass[b] == 0 && !fixed) {
        const int ghost = rods.edges.add(q_rest, edge_inertia, true);
        add_bend_twist(e, ghost, 0.5 * l, sec);
        rods.items.push_back(bt_item());
      }
      prev_edge = e;
      prev_length = l;
      prev_section = sec;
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

}  // namespace

void finish_model(Model& model, const Eigen::Matrix3Xi& lattice_index,
                  const std::vector<std::vector<int>>& rod_chains, ModelParts parts) {
  assemble(model, lattice_members(lattice_index), nullptr, rod_chains, parts);
}

void finish_model(Model& model, const SampledTopology& topology,
                  const std::vector<std::vector<int>>& rod_chains, ModelParts parts) {
  assemble(model, topology.members, &topology, rod_chains, parts);
}

}  // namespace pbdwood
