#include "pbdwood/solver/skinning.hpp"

#include <vector>

namespace pbdwood {

void skin_fracture_mesh(const FractureMesh& mesh, const Model& model, Eigen::Matrix3Xd& x) {
  const Particles& p = model.particles;
  const ShapeMatchingGroups& G = model.groups;
  std::vector<int> group_of(static_cast<std::size_t>(p.size()), -1);
  for (int g = 0; g < G.size(); ++g) group_of[static_cast<std::size_t>(G.centre[g])] = g;
  x.resize(3, mesh.vertex_count());
#pragma omp parallel for schedule(dynamic, 256)
  for (int i = 0; i < mesh.cells(); ++i) {
    const int g = group_of[static_cast<std::size_t>(i)];
    // The particles that carry cell i: i itself, then its group's current members.
    int carriers[kMaxGroupMembers + 1];
    int count = 0;
    carriers[count++] = i;
    if (g >= 0)
      for (int k = G.begin(g); k < G.end(g) && count <= kMaxGroupMembers; ++k)
        if (G.members[k] != i) carriers[count++] = G.members[k];
    Eigen::Matrix3d R[kMaxGroupMembers + 1];
    for (int c = 0; c < count; ++c)
      R[c] = p.q[static_cast<std::size_t>(carriers[c])].toRotationMatrix();
    for (int v = mesh.vertex_offsets[i]; v < mesh.vertex_offsets[i + 1]; ++v) {
      const Eigen::Vector3d X = mesh.rest_vertices.col(v);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight = 0;
      for (int c = 0; c < count; ++c) {
        const int j = carriers[c];
        const Eigen::Vector3d r = X - p.rest_x.col(j);
        const double d2 = r.squaredNorm();
        const Eigen::Vector3d carried = p.x.col(j) + R[c] * r;
        if (d2 == 0) {  // on the particle: its motion alone
          sum = carried;
          weight = 1;
          break;
        }
        sum += carried / d2;
        weight += 1 / d2;
      }
      x.col(v) = sum / weight;
    }
  }
}

}  // namespace pbdwood
