#include "pbdwood/global/dofs.hpp"

#include <cmath>

namespace pbdwood {

FreeDofs::FreeDofs(const Model& m) {
  const Particles& p = m.particles;
  position.resize(p.size());
  rotation.resize(p.size());
  for (int i = 0; i < p.size(); ++i) {
    position[i] = p.inv_mass[i] > 0;
    rotation[i] = p.inv_inertia[i] > 0;
  }
  const RodEdges& edges = m.rods.edges;
  edge.resize(edges.size());
  for (int e = 0; e < edges.size(); ++e) edge[e] = !edges.fixed[e] && !edges.cut[e];
  handle_sliding.assign(m.handles.size(), {0, 0});
  for (std::size_t k = 0; k < m.handles.size(); ++k) {
    const Handle& hd = m.handles[k];
    handle_sliding[k].first = static_cast<int>(sliding.size());
    if (hd.kind == Handle::Kind::roller) {
      for (int i : hd.particles) {
        if (!position[i]) continue;
        sliding.push_back(i);
        sliding_normal.push_back(hd.normal);
      }
    } else if (hd.partial()) {
      // The prescribed axes are orthogonal, so the product of their projections is the
      // projection onto the free axes (position_projections).
      for (int i : hd.particles) {
        if (!position[i]) continue;
        for (int c = 0; c < 3; ++c) {
          if (!hd.components[static_cast<std::size_t>(c)]) continue;
          sliding.push_back(i);
          sliding_normal.push_back(Eigen::Vector3d::Unit(c));
        }
      }
    }
    handle_sliding[k].second = static_cast<int>(sliding.size());
  }
}

void FreeDofs::project(Eigen::VectorXd& v) const {
  const int n = static_cast<int>(position.size());
  for (int i = 0; i < n; ++i) {
    if (!position[i]) v.segment<3>(DofLayout::x(i)).setZero();
    if (!rotation[i]) v.segment<3>(DofLayout::theta(i)).setZero();
  }
  const int base = 6 * n;
  for (std::size_t e = 0; e < edge.size(); ++e)
    if (!edge[e]) v.segment<3>(base + 3 * static_cast<int>(e)).setZero();
  for (std::size_t k = 0; k < sliding.size(); ++k) {
    auto x = v.segment<3>(DofLayout::x(sliding[k]));
    x -= sliding_normal[k] * sliding_normal[k].dot(x);
  }
}

std::vector<Eigen::Matrix3d> FreeDofs::position_projections() const {
  std::vector<Eigen::Matrix3d> P(position.size(), Eigen::Matrix3d::Identity());
  for (std::size_t i = 0; i < position.size(); ++i)
    if (!position[i]) P[i].setZero();
  for (std::size_t k = 0; k < sliding.size(); ++k)
    P[sliding[k]] =
        (Eigen::Matrix3d::Identity() - sliding_normal[k] * sliding_normal[k].transpose()) *
        P[sliding[k]];
  return P;
}

Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle < 1e-12) {
    // Second-order series: exp(theta) = (theta / 2, 1 - |theta|^2 / 8) + O(|theta|^3).
    Eigen::Quaterniond q(1.0 - angle * angle / 8.0, 0.5 * theta.x(), 0.5 * theta.y(),
                         0.5 * theta.z());
    return q.normalized();
  }
  const double s = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * theta.x(), s * theta.y(), s * theta.z());
}

void apply_increment(Model& m, const Eigen::VectorXd& d) {
  Particles& p = m.particles;
  const int n = p.size();
  for (int i = 0; i < n; ++i) {
    p.x.col(i) += d.segment<3>(DofLayout::x(i));
    const Eigen::Vector3d t = d.segment<3>(DofLayout::theta(i));
    if (t.squaredNorm() > 0) p.q[i] = (exp_rotation(t) * p.q[i]).normalized();
  }
  RodEdges& edges = m.rods.edges;
  for (int e = 0; e < edges.size(); ++e) {
    const Eigen::Vector3d t = d.segment<3>(6 * n + 3 * e);
    if (t.squaredNorm() > 0) edges.q[e] = (exp_rotation(t) * edges.q[e]).normalized();
  }
}

}  // namespace pbdwood
