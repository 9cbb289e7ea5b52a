#include "pbdwood/mesh/fibre_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "pbdwood/mesh/point_grid.hpp"

namespace pbdwood {

namespace {

/// SplitMix64 (Steele, Lea and Flood 2014), and uniform doubles in [0, 1) from its top 53 bits.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  Eigen::Vector3d in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const double a = uniform(), b = uniform(), c = uniform();
    return lo + Eigen::Vector3d(a, b, c).cwiseProduct(hi - lo);
  }
  /// A direction uniform on the unit sphere (rejection from the cube).
  Eigen::Vector3d direction() {
    for (;;) {
      const double a = 2 * uniform() - 1, b = 2 * uniform() - 1, c = 2 * uniform() - 1;
      const Eigen::Vector3d d(a, b, c);
      const double n2 = d.squaredNorm();
      if (n2 > 1e-6 && n2 <= 1) return d / std::sqrt(n2);
    }
  }
};

bool inside_with_margin(const SolidRegion& solid, const Eigen::Vector3d& x, double margin) {
  if (!solid.inside(x)) return false;
  for (int a = 0; a < 3; ++a)
    for (double s : {-margin, margin}) {
      Eigen::Vector3d y = x;
      y[a] += s;
      if (!solid.inside(y)) return false;
    }
  return true;
}

/// Bridson's Poisson disk sampling: candidates in the shell [r, 2r] around active samples, 30
/// per sample. When the front dies out (a part of the solid it cannot reach), darts thrown over
/// the bounding box restart it, twice as many as the box holds samples.
std::vector<Eigen::Vector3d> poisson_seeds(const SolidRegion& solid, double r, double margin,
                                           SplitMix64& rng) {
  constexpr int kCandidates = 30;
  const Eigen::Vector3d lo = solid.lower(), hi = solid.upper();
  PointGrid grid(lo, hi, r);
  std::vector<Eigen::Vector3d> seeds;
  auto far_enough = [&](const Eigen::Vector3d& x) {
    bool ok = true;
    grid.for_each_near(x, r, [&](int id) { ok = ok && (seeds[id] - x).squaredNorm() >= r * r; });
    return ok;
  };
  auto accept = [&](const Eigen::Vector3d& x) {
    if (!solid.inside(x) || !far_enough(x) || !inside_with_margin(solid, x, margin)) return false;
    grid.add(static_cast<int>(seeds.size()), x);
    seeds.push_back(x);
    return true;
  };
  const double darts = 2.0 * (hi - lo).prod() / (r * r * r) + 100;
  std::vector<int> active;
  for (double d = 0; d < darts; ++d) {
    if (!accept(rng.in_box(lo, hi))) continue;
    active.push_back(static_cast<int>(seeds.size()) - 1);
    while (!active.empty()) {
      const int s = active.back();
      bool placed = false;
      for (int c = 0; c < kCandidates && !placed; ++c) {
        const Eigen::Vector3d x = seeds[s] + r * (1 + rng.uniform()) * rng.direction();
        if (accept(x)) {
          active.push_back(static_cast<int>(seeds.size()) - 1);
          placed = true;
        }
      }
      if (!placed) active.erase(std::find(active.begin(), active.end(), s));
    }
  }
  return seeds;
}

/// The unit fibre direction at x, or nothing where the field is undefined.
std::optional<Eigen::Vector3d> fibre_at(const wood::FiberField& fibres, const Eigen::Vector3d& x) {
  try {
    return Eigen::Vector3d(fibres.frame_at(x).col(0).normalized());
  } catch (const std::domain_error&) {
    return std::nullopt;
  }
}

}  // namespace

FibreSampling sample_fibres(const SolidRegion& solid, const wood::FiberField& fibres,
                            double spacing, std::uint64_t random_seed) {
  using Rule = FibreSamplingRule;
  const double h = spacing, clearance = Rule::clearance * h, margin = Rule::margin * h;
  SplitMix64 rng{random_seed};
  std::vector<Eigen::Vector3d> x = poisson_seeds(solid, Rule::seed_distance * h, margin, rng);
  const int n_seeds = static_cast<int>(x.size());
  enum class State : unsigned char { seed, rod, deleted };
  std::vector<State> state(x.size(), State::seed);
  PointGrid grid(solid.lower(), solid.upper(), clearance);
  for (int i = 0; i < n_seeds; ++i) grid.add(i, x[i]);

  const double diagonal = (solid.upper() - solid.lower()).norm();
  const int max_steps = static_cast<int>(4 * diagonal / h) + 10;
  // One step of rod growth from the tip `tip` along sign * L (midpoint rule on the field):
  // returns the new particle, or -1 where the rod ends.
  auto grow = [&](int tip, double sign, const Eigen::Vector3d& previous_direction,
                  Eigen::Vector3d& direction) -> int {
    const auto d1 = fibre_at(fibres, x[tip]);
    if (!d1) return -1;
    Eigen::Vector3d a = *d1;
    if (a.dot(previous_direction) < 0 || (previous_direction.isZero() && sign < 0)) a = -a;
    const auto d2 = fibre_at(fibres, x[tip] + 0.5 * h * a);
    if (!d2) return -1;
    direction = d2->dot(a) < 0 ? Eigen::Vector3d(-*d2) : *d2;
    const Eigen::Vector3d q = x[tip] + h * direction;
    if (!inside_with_margin(solid, q, margin)) return -1;
    std::vector<int> absorbed;
    bool blocked = false;
    grid.for_each_near(q, clearance, [&](int id) {
      if (id == tip || state[id] == State::deleted) return;
      if ((x[id] - q).squaredNorm() >= clearance * clearance) return;
      if (state[id] == State::rod)
        blocked = true;
      else
        absorbed.push_back(id);
    });
    if (blocked) return -1;
    for (int id : absorbed) {
      state[id] = State::deleted;
      grid.remove(id, x[id]);
    }
    const int id = static_cast<int>(x.size());
    x.push_back(q);
    state.push_back(State::rod);
    grid.add(id, q);
    return id;
  };

  std::vector<std::vector<int>> rods;
  for (int s0 = 0; s0 < n_seeds; ++s0) {
    if (state[s0] != State::seed) continue;
    state[s0] = State::rod;
    std::vector<int> forward{s0}, backward;
    for (double sign : {1.0, -1.0}) {
      std::vector<int>& chain = sign > 0 ? forward : backward;
      Eigen::Vector3d direction = Eigen::Vector3d::Zero(), next_direction;
      int tip = s0;
      for (int step = 0; step < max_steps; ++step) {
        const int q = grow(tip, sign, direction, next_direction);
        if (q < 0) break;
        chain.push_back(q);
        tip = q;
        direction = next_direction;
      }
    }
    std::vector<int> chain(backward.rbegin(), backward.rend());
    chain.insert(chain.end(), forward.begin(), forward.end());
    rods.push_back(std::move(chain));
  }

  // Compact: the particles on rods, numbered rod after rod.
  FibreSampling out;
  std::size_t n = 0;
  for (const auto& r : rods) n += r.size();
  out.positions.resize(3, static_cast<Eigen::Index>(n));
  int next = 0;
  for (auto& r : rods) {
    for (int& id : r) {
      out.positions.col(next) = x[id];
      id = next++;
    }
  }
  out.rods = std::move(rods);
  return out;
}

}  // namespace pbdwood
