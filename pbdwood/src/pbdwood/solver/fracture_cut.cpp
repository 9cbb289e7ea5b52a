#include "pbdwood/solver/fracture_cut.hpp"

#include <algorithm>
#include <numeric>

#include "pbdwood/solver/solver.hpp"

namespace pbdwood {

namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

FractureIndex::FractureIndex(const Model& m) {
  const int n = m.particles.size();
  group_of.assign(n, -1);
  for (int g = 0; g < m.groups.size(); ++g) group_of[m.groups.centre[g]] = g;
  segment_offsets.assign(n + 1, 0);
  const std::vector<StretchShearConstraint>& ss = m.rods.stretch_shear;
  for (const StretchShearConstraint& s : ss) {
    ++segment_offsets[s.p0 + 1];
    ++segment_offsets[s.p1 + 1];
  }
  std::partial_sum(segment_offsets.begin(), segment_offsets.end(), segment_offsets.begin());
  segments.resize(static_cast<std::size_t>(segment_offsets[n]));
  std::vector<int> fill(segment_offsets.begin(), segment_offsets.end() - 1);
  for (int k = 0; k < static_cast<int>(ss.size()); ++k) {
    segments[fill[ss[k].p0]++] = k;
    segments[fill[ss[k].p1]++] = k;
  }
}

LinksAcross links_across(const Model& m, const FractureIndex& index, int g,
                         const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  const ShapeMatchingGroups& G = m.groups;
  const Eigen::Matrix3Xd& X = m.particles.rest_x;
  const auto above = [&](int i) { return normal.dot(X.col(i) - point) >= 0; };
  std::vector<int> members(G.members.begin() + G.begin(g), G.members.begin() + G.end(g));
  std::sort(members.begin(), members.end());
  const auto in_g = [&](int i) { return std::binary_search(members.begin(), members.end(), i); };
  LinksAcross out;
  if (std::all_of(members.begin(), members.end(), above) ||
      std::none_of(members.begin(), members.end(), above))
    return out;
  // Two rings of groups: those built around the members of the groups built around g's members.
  std::vector<int> near;
  for (int i : members) {
    const int h = index.group_of[i];
    if (h < 0) continue;
    for (int k = G.begin(h); k < G.end(h); ++k) {
      const int j = index.group_of[G.members[k]];
      if (j >= 0) near.push_back(j);
    }
  }
  std::sort(near.begin(), near.end());
  near.erase(std::unique(near.begin(), near.end()), near.end());
  std::vector<int> far;
  for (int h : near) {
    const bool side = above(G.centre[h]);
    bool holds_own_side = false;
    far.clear();
    for (int k = G.begin(h); k < G.end(h); ++k) {
      const int i = G.members[k];
      if (!in_g(i)) continue;
      if (above(i) == side)
        holds_own_side = true;
      else
        far.push_back(i);
    }
    if (!holds_own_side || far.empty()) continue;
    out.groups.push_back(h);
    out.far_members.push_back(far);
  }
  for (int i : members)
    for (int k = index.segment_offsets[i]; k < index.segment_offsets[i + 1]; ++k) {
      const StretchShearConstraint& s = m.rods.stretch_shear[index.segments[k]];
      if (s.p0 == i && in_g(s.p1) && above(s.p0) != above(s.p1))
        out.segments.push_back(index.segments[k]);
    }
  return out;
}

CutCount cut_group(Solver& solver, const FractureIndex& index, int g, const Eigen::Vector3d& point,
                   const Eigen::Vector3d& normal) {
  const LinksAcross links = links_across(solver.model(), index, g, point, normal);
  CutCount count;
  for (std::size_t k = 0; k < links.groups.size(); ++k)
    for (int i : links.far_members[k])
      count.members += solver.remove_group_member(links.groups[k], i) ? 1 : 0;
  for (int s : links.segments)
    count.edges += solver.cut_rod_edge(solver.model().rods.stretch_shear[s].edge) ? 1 : 0;
  return count;
}

int count_fragments(const Model& m) {
  const int n = m.particles.size();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const auto join = [&](int a, int b) { parent[find_root(parent, a)] = find_root(parent, b); };
  for (int g = 0; g < m.groups.size(); ++g)
    for (int k = m.groups.begin(g); k < m.groups.end(g); ++k)
      join(m.groups.centre[g], m.groups.members[k]);
  for (const StretchShearConstraint& s : m.rods.stretch_shear)
    if (m.rods.active(s)) join(s.p0, s.p1);
  int roots = 0;
  for (int i = 0; i < n; ++i) roots += find_root(parent, i) == i;
  return roots;
}

}  // namespace pbdwood
