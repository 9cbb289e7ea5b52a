#include "pbdwood/global/coarse_space.hpp"

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pbdwood {

struct CoarseSpace::Factor {
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> cholmod;
};

CoarseSpace::CoarseSpace(int min_block_cells, bool affine)
    : m_min_block_cells(std::max(1, min_block_cells)), m_modes(affine ? 12 : 6) {}
CoarseSpace::~CoarseSpace() = default;
CoarseSpace::CoarseSpace(CoarseSpace&&) noexcept = default;
CoarseSpace& CoarseSpace::operator=(CoarseSpace&&) noexcept = default;

namespace {

/// The blocks of b^3 lattice cells in fibre coordinates that hold particles, and how far (in
/// blocks, per axis) one term of the energy reaches.
struct BlockGrid {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  std::vector<int> id;  ///< dense over dims, -1 where no particle lies
  std::vector<Eigen::Vector3i> coord;
  std::vector<int> particle_block, edge_block;  ///< edge_block -1 for an edge without a segment
  Eigen::Vector3i reach = Eigen::Vector3i::Zero();

  int size() const { return static_cast<int>(coord.size()); }
  int at(const Eigen::Vector3i& c) const {
    if ((c.array() < 0).any() || (c.array() >= dims.array()).any()) return -1;
    return id[(static_cast<std::size_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x()];
  }
  /// Calls f(b2) for every block within reach of block b (b itself included).
  template <class F>
  void for_neighbours(int b, F&& f) const {
    const Eigen::Vector3i& cb = coord[b];
    for (int dz = -reach.z(); dz <= reach.z(); ++dz)
      for (int dy = -reach.y(); dy <= reach.y(); ++dy)
        for (int dx = -reach.x(); dx <= reach.x(); ++dx) {
          const int b2 = at(cb + Eigen::Vector3i(dx, dy, dz));
          if (b2 >= 0) f(b2);
        }
  }
};

BlockGrid make_block_grid(const Model& m, int block_cells) {
  const Particles& p = m.particles;
  const RodSet& rods = m.rods;
  const int n = p.size();
  BlockGrid grid;
  const Eigen::Matrix3d F = m.fibre_frame.toRotationMatrix();
  Eigen::Vector3d smin = Eigen::Vector3d::Constant(1e300);
  for (int i = 0; i < n; ++i) smin = smin.cwiseMin(F.transpose() * p.rest_x.col(i));
  const Eigen::Vector3d size = block_cells * m.cell_size;
  std::vector<Eigen::Vector3i> cell(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d s = (F.transpose() * p.rest_x.col(i) - smin).cwiseQuotient(size);
    cell[i] = Eigen::Vector3i(static_cast<int>(std::floor(s.x() + 1e-9)),
                              static_cast<int>(std::floor(s.y() + 1e-9)),
                              static_cast<int>(std::floor(s.z() + 1e-9)));
    grid.dims = grid.dims.cwiseMax(cell[i] + Eigen::Vector3i::Ones());
  }
  grid.id.assign(static_cast<std::size_t>(grid.dims.prod()), -1);
  grid.particle_block.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i& c = cell[i];
    int& id =
        grid.id[(static_cast<std::size_t>(c.z()) * grid.dims.y() + c.y()) * grid.dims.x() + c.x()];
    if (id < 0) {
      id = grid.size();
      grid.coord.push_back(c);
    }
    grid.particle_block[i] = id;
  }
  grid.edge_block.assign(rods.edges.size(), -1);
  for (const StretchShearConstraint& s : rods.stretch_shear)
    grid.edge_block[s.edge] = grid.particle_block[s.p0];

  // The reach: the largest block-coordinate span of any one term.
  auto span = [&](std::initializer_list<int> bs) {
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(1 << 30), hi = -lo;
    for (int b : bs) {
      if (b < 0) continue;
      lo = lo.cwiseMin(grid.coord[b]);
      hi = hi.cwiseMax(grid.coord[b]);
    }
    if (lo.x() <= hi.x()) grid.reach = grid.reach.cwiseMax(hi - lo);
  };
  const ShapeMatchingGroups& G = m.groups;
  for (int g = 0; g < G.size(); ++g) {
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(1 << 30), hi = -lo;
    for (int k = G.offsets[g]; k < G.end(g); ++k) {
      lo = lo.cwiseMin(grid.coord[grid.particle_block[G.members[k]]]);
      hi = hi.cwiseMax(grid.coord[grid.particle_block[G.members[k]]]);
    }
    grid.reach = grid.reach.cwiseMax(hi - lo);
  }
  const std::vector<int>& pb = grid.particle_block;
  const std::vector<int>& eb = grid.edge_block;
  for (const StretchShearConstraint& s : rods.stretch_shear) span({pb[s.p0], pb[s.p1], eb[s.edge]});
  for (const BendTwistConstraint& b : rods.bend_twist) span({eb[b.e0], eb[b.e1]});
  for (const CouplingConstraint& c : rods.coupling) span({pb[c.particle], eb[c.edge]});
  return grid;
}

/// The pattern of P^T H P (lower triangle): every pair of blocks within reach, all their modes.
Eigen::SparseMatrix<double> coarse_pattern(const BlockGrid& grid, int modes) {
  std::vector<Eigen::Triplet<double>> t;
  for (int b = 0; b < grid.size(); ++b)
    grid.for_neighbours(b, [&](int b2) {
      if (b2 > b) return;
      for (int r = 0; r < modes; ++r)
        for (int c = 0; c < modes; ++c)
          if (b2 < b || c <= r) t.emplace_back(modes * b + r, modes * b2 + c, 1.0);
    });
  const int n = modes * grid.size();
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

/// nnz(L) of the coarse matrix's Cholesky factor, from CHOLMOD's symbolic analysis.
double predicted_factor_nonzeros(const BlockGrid& grid, int modes) {
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> analysis;
  analysis.analyzePattern(coarse_pattern(grid, modes));
  return analysis.cholmod().lnz;
}

}  // namespace

void CoarseSpace::setup(const Model& m, const FreeDofs& free, const HessianOperator& H,
                        double budget_nonzeros) {
  const int M = m_modes;
  // The block size: the smallest from m_min_block_cells whose factor fits the budget (larger
  // blocks mean a smaller, sparser coarse matrix); the search ends at 16 cells a side.
  BlockGrid grid = make_block_grid(m, m_min_block_cells);
  m_block_cells = m_min_block_cells;
  while (m_block_cells < 16 && predicted_factor_nonzeros(grid, M) > budget_nonzeros)
    grid = make_block_grid(m, ++m_block_cells);
  const int nb = grid.size();
  m_size = M * nb;
  set_offsets(m, grid.particle_block, grid.edge_block, nb);

  // Probing: colour classes of blocks 2 reach + 1 apart per axis; for each class and mode, one
  // product H P e gives every coarse column of the class (their supports never meet in one row
  // of P^T H).
  const Eigen::Vector3i modulus = 2 * grid.reach + Eigen::Vector3i::Ones();
  std::vector<std::vector<int>> classes(static_cast<std::size_t>(modulus.prod()));
  for (int b = 0; b < nb; ++b) {
    const Eigen::Vector3i c = grid.coord[b];
    classes[(c.z() % modulus.z() * modulus.y() + c.y() % modulus.y()) * modulus.x() +
            c.x() % modulus.x()]
        .push_back(b);
  }
  std::vector<Eigen::Triplet<double>> hc;
  const int fine = DofLayout(m).size();
  Eigen::VectorXd v(fine), u(fine), w(m_size), e(m_size);
  m_setup_products = 0;
  for (const std::vector<int>& members : classes) {
    if (members.empty()) continue;
    for (int k = 0; k < M; ++k) {
      e.setZero();
      for (int b : members) e[M * b + k] = 1.0;
      v.setZero();
      prolong_add(e, v);
      free.project(v);
      u.setZero();
      H(v, u);
      ++m_setup_products;
      restrict_to(u, w);
      for (int b : members)
        grid.for_neighbours(b, [&](int b2) {
          for (int k2 = 0; k2 < M; ++k2)
            if (w[M * b2 + k2] != 0) hc.emplace_back(M * b2 + k2, M * b + k, w[M * b2 + k2]);
        });
    }
  }
  Eigen::SparseMatrix<double> Hc(m_size, m_size);
  Hc.setFromTriplets(hc.begin(), hc.end());
  // Coarse modes with no free fine DoF (a block inside a clamp) have empty rows; give them a unit
  // diagonal of the matrix's scale (P maps them to zero, so their values never matter).
  double dmax = 0;
  for (int i = 0; i < m_size; ++i) dmax = std::max(dmax, Hc.coeff(i, i));
  std::vector<Eigen::Triplet<double>> fix;
  for (int i = 0; i < m_size; ++i)
    if (Hc.coeff(i, i) <= 1e-13 * dmax) fix.emplace_back(i, i, dmax);
  if (!fix.empty()) {
    Eigen::SparseMatrix<double> D(m_size, m_size);
    D.setFromTriplets(fix.begin(), fix.end());
    Hc += D;
  }
  if (!m_factor) m_factor = std::make_unique<Factor>();
  m_factor->cholmod.compute(Hc);
  if (m_factor->cholmod.info() != Eigen::Success)
    throw std::runtime_error("global solver: the coarse Galerkin matrix is not positive definite");
}

void CoarseSpace::set_offsets(const Model& m, std::vector<int> particle_block,
                              std::vector<int> edge_block, int blocks) {
  const Particles& p = m.particles;
  const int n = p.size();
  std::vector<Eigen::Vector3d> centroid(blocks, Eigen::Vector3d::Zero());
  std::vector<double> block_mass(blocks, 0.0);
  for (int i = 0; i < n; ++i) {
    centroid[particle_block[i]] += p.mass[i] * p.x.col(i);
    block_mass[particle_block[i]] += p.mass[i];
  }
  for (int b = 0; b < blocks; ++b) centroid[b] /= block_mass[b];
  m_offset.resize(3, n);
  for (int i = 0; i < n; ++i) m_offset.col(i) = p.x.col(i) - centroid[particle_block[i]];
  m_particle_block = std::move(particle_block);
  m_edge_block = std::move(edge_block);
}

void CoarseSpace::prolong_add(const Eigen::VectorXd& c, Eigen::VectorXd& v) const {
  const int n = static_cast<int>(m_particle_block.size()), M = m_modes;
  for (int i = 0; i < n; ++i) {
    const int o = M * m_particle_block[i];
    const Eigen::Vector3d y = m_offset.col(i);
    const Eigen::Vector3d w = c.segment<3>(o + 3);
    Eigen::Vector3d x = c.segment<3>(o) + w.cross(y);
    if (M == 12) {
      // S = [[s0, s5, s4], [s5, s1, s3], [s4, s3, s2]].
      const auto s = c.segment<6>(o + 6);
      x += Eigen::Vector3d(s[0] * y.x() + s[5] * y.y() + s[4] * y.z(),
                           s[5] * y.x() + s[1] * y.y() + s[3] * y.z(),
                           s[4] * y.x() + s[3] * y.y() + s[2] * y.z());
    }
    v.segment<3>(DofLayout::x(i)) += x;
    v.segment<3>(DofLayout::theta(i)) += w;
  }
  for (std::size_t e = 0; e < m_edge_block.size(); ++e)
    if (m_edge_block[e] >= 0)
      v.segment<3>(6 * n + 3 * static_cast<int>(e)) += c.segment<3>(M * m_edge_block[e] + 3);
}

void CoarseSpace::restrict_to(const Eigen::VectorXd& r, Eigen::VectorXd& c) const {
  const int n = static_cast<int>(m_particle_block.size()), M = m_modes;
  c.setZero(m_size);
  for (int i = 0; i < n; ++i) {
    const int o = M * m_particle_block[i];
    const Eigen::Vector3d y = m_offset.col(i);
    const Eigen::Vector3d f = r.segment<3>(DofLayout::x(i));
    c.segment<3>(o) += f;
    c.segment<3>(o + 3) += y.cross(f) + r.segment<3>(DofLayout::theta(i));
    if (M == 12) {
      auto s = c.segment<6>(o + 6);
      s[0] += y.x() * f.x(), s[1] += y.y() * f.y(), s[2] += y.z() * f.z();
      s[3] += y.z() * f.y() + y.y() * f.z();
      s[4] += y.z() * f.x() + y.x() * f.z();
      s[5] += y.y() * f.x() + y.x() * f.y();
    }
  }
  for (std::size_t e = 0; e < m_edge_block.size(); ++e)
    if (m_edge_block[e] >= 0)
      c.segment<3>(M * m_edge_block[e] + 3) += r.segment<3>(6 * n + 3 * static_cast<int>(e));
}

void CoarseSpace::add_correction(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  Eigen::VectorXd rc;
  restrict_to(r, rc);
  prolong_add(m_factor->cholmod.solve(rc), z);
}

std::size_t CoarseSpace::memory_bytes() const {
  std::size_t bytes = (m_particle_block.size() + m_edge_block.size()) * sizeof(int) +
                      static_cast<std::size_t>(m_offset.size()) * sizeof(double);
  if (m_factor) bytes += m_factor->cholmod.cholmod().memory_inuse;
  return bytes;
}

}  // namespace pbdwood
