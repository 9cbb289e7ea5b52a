#include "wood/fibre_samples.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <nanoflann.hpp>
#include <stdexcept>

namespace wood {

namespace {
/// nanoflann's dataset interface over the 3 x N sample positions.
struct Cloud {
  const Eigen::Matrix3Xd* x;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(x->cols()); }
  double kdtree_get_pt(std::size_t i, std::size_t a) const {
    return (*x)(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(i));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, Cloud, double, std::size_t>, Cloud, 3, std::size_t>;
}  // namespace

struct FibreSamples::Tree {
  Cloud cloud;
  KdTree index;
  explicit Tree(const Eigen::Matrix3Xd& x)
      : cloud{&x}, index(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    index.buildIndex();
  }
};

FibreSamples::FibreSamples(Eigen::Matrix3Xd x, Eigen::Matrix3Xd L, Eigen::Matrix3Xd R)
    : m_x(std::move(x)), m_L(std::move(L)), m_R(std::move(R)) {
  if (m_x.cols() < 1 || m_L.cols() != m_x.cols() || m_R.cols() != m_x.cols())
    throw std::invalid_argument("FibreSamples: needs as many L and R as positions, at least one");
  for (Eigen::Index i = 0; i < m_x.cols(); ++i) {
    m_L.col(i).normalize();
    m_R.col(i) = (m_R.col(i) - m_R.col(i).dot(m_L.col(i)) * m_L.col(i)).normalized();
  }
  m_tree = std::make_unique<Tree>(m_x);
}

FibreSamples::~FibreSamples() = default;

Eigen::Matrix3d FibreSamples::frame_at(const Eigen::Vector3d& x) const {
  const std::size_t n = static_cast<std::size_t>(m_x.cols());
  const std::size_t query = std::min<std::size_t>(kNeighbours + 1, n);
  std::array<std::size_t, kNeighbours + 1> id{};
  std::array<double, kNeighbours + 1> d2{};
  const std::size_t found = m_tree->index.knnSearch(x.data(), query, id.data(), d2.data());
  const auto frame = [](const Eigen::Vector3d& L, const Eigen::Vector3d& R) {
    Eigen::Matrix3d Q;
    Q << L, R, L.cross(R);
    return Q;
  };
  const Eigen::Vector3d L0 = m_L.col(static_cast<Eigen::Index>(id[0]));
  const Eigen::Vector3d R0 = m_R.col(static_cast<Eigen::Index>(id[0]));
  // At a sample (to rounding of the coordinates) the interpolant is the sample.
  const double scale = 1 + x.norm();
  if (d2[0] <= 1e-24 * scale * scale) return frame(L0, R0);
  // With fewer than k + 1 samples, all of them are blended with plain 1 / d^2 weights.
  // So are they where the (k+1)-th lies as near as the first (every modified weight is zero).
  const bool modified = found == kNeighbours + 1 && d2[kNeighbours] > d2[0];
  const std::size_t blended = std::min<std::size_t>(found, kNeighbours);
  const double reach = modified ? std::sqrt(d2[kNeighbours]) : 0;
  Eigen::Vector3d L = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < blended; ++k) {
    const double d = std::sqrt(d2[k]);
    const double w = modified ? std::pow((reach - d) / (reach * d), 2) : 1 / d2[k];
    const Eigen::Vector3d Lk = m_L.col(static_cast<Eigen::Index>(id[k]));
    const Eigen::Vector3d Rk = m_R.col(static_cast<Eigen::Index>(id[k]));
    L += w * (Lk.dot(L0) < 0 ? -Lk : Lk);
    r += w * (Rk.dot(R0) < 0 ? -Rk : Rk);
  }
  const double tiny = 1e-9 * (L.norm() + r.norm());
  if (!(L.norm() > tiny)) throw std::domain_error("fibers: the sampled L directions cancel here");
  L.normalize();
  r -= r.dot(L) * L;
  if (!(r.norm() > tiny)) throw std::domain_error("fibers: the sampled R directions cancel here");
  return frame(L, r.normalized());
}

}  // namespace wood
