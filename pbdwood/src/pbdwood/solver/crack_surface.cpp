#include "pbdwood/solver/crack_surface.hpp"

namespace pbdwood {

namespace {

std::vector<int> groups_by_centre(const Model& m) {
  std::vector<int> group_of(static_cast<std::size_t>(m.particles.size()), -1);
  for (int g = 0; g < m.groups.size(); ++g)
    group_of[static_cast<std::size_t>(m.groups.centre[g])] = g;
  return group_of;
}

bool in_group(const ShapeMatchingGroups& G, int g, int i) {
  if (g < 0) return false;
  for (int k = G.begin(g); k < G.end(g); ++k)
    if (G.members[k] == i) return true;
  return false;
}

/// Whether one of i, j is a member of the group centred on the other.
bool particles_linked(const Model& model, const std::vector<int>& group_of, int i, int j) {
  return in_group(model.groups, group_of[static_cast<std::size_t>(i)], j) ||
         in_group(model.groups, group_of[static_cast<std::size_t>(j)], i);
}

/// Per particle, the particles an uncut rod segment joins it to.
std::vector<std::vector<int>> rod_partners(const Model& m) {
  std::vector<std::vector<int>> partners(static_cast<std::size_t>(m.particles.size()));
  for (const StretchShearConstraint& s : m.rods.stretch_shear)
    if (m.rods.active(s)) {
      partners[static_cast<std::size_t>(s.p0)].push_back(s.p1);
      partners[static_cast<std::size_t>(s.p1)].push_back(s.p0);
    }
  return partners;
}

/// Per triangle, whether the two cells it separates are linked now (false on the surface).
std::vector<char> linked_faces(const FractureMesh& mesh, const Model& m) {
  const std::vector<int> group_of = groups_by_centre(m);
  const std::vector<std::vector<int>> rods = rod_partners(m);
  std::vector<char> linked(static_cast<std::size_t>(mesh.triangle_count()), 0);
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const int i = mesh.triangle_cell[static_cast<std::size_t>(t)];
    const int j = mesh.triangle_neighbour[static_cast<std::size_t>(t)];
    if (j == kSurfaceFace) continue;
    bool rod = false;
    for (int k : rods[static_cast<std::size_t>(i)]) rod = rod || k == j;
    linked[static_cast<std::size_t>(t)] = rod || particles_linked(m, group_of, i, j);
  }
  return linked;
}

}  // namespace

CrackSurface::CrackSurface(const FractureMesh& mesh, const Model& model)
    : m_linked_at_rest(linked_faces(mesh, model)) {}

std::vector<FaceState> CrackSurface::faces(const FractureMesh& mesh, const Model& model) const {
  const std::vector<char> linked = linked_faces(mesh, model);
  std::vector<FaceState> state(linked.size(), face_inside);
  for (std::size_t t = 0; t < state.size(); ++t) {
    if (mesh.triangle_neighbour[t] == kSurfaceFace)
      state[t] = face_surface;
    else if (m_linked_at_rest[t] && !linked[t])
      state[t] = face_crack;
  }
  return state;
}

}  // namespace pbdwood
