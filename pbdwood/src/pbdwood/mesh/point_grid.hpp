#pragma once
// A uniform grid of buckets over a box, for the neighbour queries of sampling: points are added
// and removed one by one, and `for_each_near` visits every point within a radius of x.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace pbdwood {

class PointGrid {
 public:
  /// Buckets of edge `cell` [m] covering [lo, hi]; points outside are clamped into the border
  /// buckets, so queries stay correct (only slower) for them.
  PointGrid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell)
      : m_lo(lo), m_cell(cell) {
    for (int a = 0; a < 3; ++a)
      m_n[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / cell)) + 1);
    m_buckets.resize(static_cast<std::size_t>(m_n[0]) * m_n[1] * m_n[2]);
  }

  void add(int id, const Eigen::Vector3d& x) { m_buckets[bucket(coord(x))].push_back(id); }
  void remove(int id, const Eigen::Vector3d& x) {
    auto& b = m_buckets[bucket(coord(x))];
    b.erase(std::remove(b.begin(), b.end(), id), b.end());
  }

  /// Calls f(id) for every point whose bucket lies within `radius` of x (a superset of the
  /// points within radius; the caller tests the distance). `positions` is 3xN by id.
  template <class F>
  void for_each_near(const Eigen::Vector3d& x, double radius, F&& f) const {
    const Eigen::Vector3i lo = coord(x - Eigen::Vector3d::Constant(radius));
    const Eigen::Vector3i hi = coord(x + Eigen::Vector3d::Constant(radius));
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k)
          for (int id : m_buckets[bucket({i, j, k})]) f(id);
  }

 private:
  Eigen::Vector3i coord(const Eigen::Vector3d& x) const {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>(std::floor((x[a] - m_lo[a]) / m_cell)), 0, m_n[a] - 1);
    return c;
  }
  std::size_t bucket(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c[0]) * m_n[1] + c[1]) * m_n[2] + c[2];
  }
  Eigen::Vector3d m_lo;
  double m_cell;
  int m_n[3];
  std::vector<std::vector<int>> m_buckets;
};

}  // namespace pbdwood
