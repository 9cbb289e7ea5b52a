#include "pbdwood/global/preconditioner.hpp"

#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <stdexcept>

namespace pbdwood {

/// The line smoother: the diagonal blocks plus the rods' banded couplings, factored. Without the
/// couplings every rod is a chain independent of the others, so in rod order (each particle's 6
/// DoFs, then the edge to the next particle, rod after rod; rod_order()) the matrix is banded
/// and its LDL^T has no fill: a simplicial factor holds it with no supernodal padding and no
/// CHOLMOD workspace. The permutation is applied out of place, into a scratch vector: Eigen's own
/// solve permutes in place, chasing the permutation's cycles across memory, which took 30 % of a
/// frame at 100 k particles (BM_GlobalFrameRefined).
struct Preconditioner::Lines {
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;  ///< DoF -> rod order
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>>
      ldlt;
  Eigen::VectorXd scratch;  ///< apply(): the right-hand side in rod order
};

Preconditioner::Preconditioner(Kind kind, int block_cells, bool affine)
    : m_kind(kind), m_coarse(block_cells, affine) {}
Preconditioner::~Preconditioner() = default;
Preconditioner::Preconditioner(Preconditioner&&) noexcept = default;
Preconditioner& Preconditioner::operator=(Preconditioner&&) noexcept = default;

namespace {

/// The projection onto a particle's free (x, theta) directions, 6x6.
Matrix6d particle_projection(const FreeDofs& free, int i, const Eigen::Matrix3d& position) {
  Matrix6d P = Matrix6d::Zero();
  P.topLeftCorner<3, 3>() = position;
  if (free.rotation[i]) P.bottomRightCorner<3, 3>().setIdentity();
  return P;
}

/// The permutation taking a DoF vector to rod order: along each rod (RodSet::chain) a particle's
/// orientation and position, then the edge that starts at it; then whatever no rod holds.
Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> rod_order(const Model& m) {
  const DofLayout dofs(m);
  const RodSet& rods = m.rods;
  std::vector<int> edge_from(m.particles.size(), -1);
  for (const StretchShearConstraint& s : rods.stretch_shear) edge_from[s.p0] = s.edge;
  Eigen::VectorXi position = Eigen::VectorXi::Constant(dofs.size(), -1);
  int next = 0;
  auto place = [&](int first, int count) {
    for (int k = 0; k < count; ++k)
      if (position[first + k] < 0) position[first + k] = next++;
  };
  for (const Rod& rod : rods.rods)
    for (int c = rod.first; c < rod.first + rod.count; ++c) {
      const int i = rods.chain[c];
      // The orientation first: it couples to its position alone, so eliminating it fills
      // nothing; the position, then the edge, couple only forward along the chain.
      place(DofLayout::theta(i), 3);
      place(DofLayout::x(i), 3);
      if (edge_from[i] >= 0) place(dofs.edge(edge_from[i]), 3);
    }
  place(0, dofs.size());
  return Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>(position);
}

/// Pi (Pi D Pi + 1 - Pi)^-1 Pi: the inverse of D on the free directions, zero on the others.
template <int n>
Eigen::Matrix<double, n, n> projected_inverse(const Eigen::Matrix<double, n, n>& D,
                                              const Eigen::Matrix<double, n, n>& P) {
  using M = Eigen::Matrix<double, n, n>;
  const M I = M::Identity();
  const M A = P * D * P + (I - P);
  return P * A.inverse() * P;
}

}  // namespace

void Preconditioner::setup(const Model& m, const GroupLinearisation& lin, double inertia_scale,
                           const FreeDofs& free, const HessianOperator& H) {
  const Particles& p = m.particles;
  const RodEdges& edges = m.rods.edges;
  std::vector<Matrix6d> blocks(p.size(), Matrix6d::Zero());
  std::vector<Eigen::Matrix3d> edge_blocks(edges.size(), Eigen::Matrix3d::Zero());
  add_elastic_diagonal_blocks(m, lin, blocks, edge_blocks);
  const std::vector<Eigen::Matrix3d> slide = free.position_projections();
  // The point smoother's inverses, unless the rod lines replace it.
  const bool point = m_kind != Kind::rod_lines;
  m_particle_inv.assign(point ? p.size() : 0, Matrix6d::Zero());
  for (int i = 0; i < p.size(); ++i) {
    const double inertia = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    blocks[i].topLeftCorner<3, 3>().diagonal().array() += inertia_scale * p.mass[i];
    blocks[i].bottomRightCorner<3, 3>().diagonal().array() += inertia_scale * inertia;
    if (point)
      m_particle_inv[i] = projected_inverse<6>(blocks[i], particle_projection(free, i, slide[i]));
  }
  m_edge_inv.assign(point ? edges.size() : 0, Eigen::Matrix3d::Zero());
  for (int e = 0; e < edges.size(); ++e) {
    if (!free.edge[e]) continue;
    edge_blocks[e].diagonal().array() += inertia_scale * edges.inertia[e];
    if (point) m_edge_inv[e] = edge_blocks[e].inverse();
  }
  if (m_kind == Kind::rod_lines) {
    if (!m_lines) m_lines = std::make_unique<Lines>();
    // Diagonal blocks and rod couplings, then every fixed or constrained direction projected out
    // (Pi A Pi + 1 - Pi).
    const DofLayout dofs(m);
    std::vector<Eigen::Triplet<double>> t;
    // The couplings stay out of the band: the particles' orientations join it only through
    // them, and they do not change the iterations (BM_GlobalFrame at 10 k: 16.2 against 16.1
    // Krylov iterations per Newton step), while they cost 0.2 KB per particle.
    add_rod_off_diagonal_blocks(m, t, false);
    for (int i = 0; i < p.size(); ++i)
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) t.emplace_back(6 * i + r, 6 * i + c, blocks[i](r, c));
    for (int e = 0; e < edges.size(); ++e)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          t.emplace_back(dofs.edge(e) + r, dofs.edge(e) + c, edge_blocks[e](r, c));
    Eigen::SparseMatrix<double> A(dofs.size(), dofs.size());
    A.setFromTriplets(t.begin(), t.end());
    std::vector<Eigen::Triplet<double>> pt;
    for (int i = 0; i < p.size(); ++i) {
      const Matrix6d Pi = particle_projection(free, i, slide[i]);
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c)
          if (Pi(r, c) != 0) pt.emplace_back(6 * i + r, 6 * i + c, Pi(r, c));
    }
    for (int e = 0; e < edges.size(); ++e)
      if (free.edge[e])
        for (int r = 0; r < 3; ++r) pt.emplace_back(dofs.edge(e) + r, dofs.edge(e) + r, 1.0);
    Eigen::SparseMatrix<double> Pi(dofs.size(), dofs.size()), I(dofs.size(), dofs.size());
    Pi.setFromTriplets(pt.begin(), pt.end());
    I.setIdentity();
    const Eigen::SparseMatrix<double> B = Pi * A * Pi + (I - Pi);
    m_lines->order = rod_order(m);
    const Eigen::SparseMatrix<double> Bp = m_lines->order * B * m_lines->order.transpose();
    m_lines->ldlt.compute(Bp);
    if (m_lines->ldlt.info() != Eigen::Success)
      throw std::runtime_error("global solver: the rod-line smoother is not positive definite");
  }
  if (m_kind != Kind::block_jacobi) m_coarse.setup(m, free, H, smoother_nonzeros());
}

double Preconditioner::smoother_nonzeros() const {
  if (m_lines) {
    const auto& L = m_lines->ldlt.matrixL().nestedExpression();
    return static_cast<double>(L.nonZeros() + L.rows());
  }
  return 36.0 * static_cast<double>(m_particle_inv.size()) + 9.0 * m_edge_inv.size();
}

void Preconditioner::jacobi(const Eigen::VectorXd& r, Eigen::VectorXd& z,
                            const FreeDofs& free) const {
  const int n = static_cast<int>(m_particle_inv.size());
  z.resize(r.size());
  for (int i = 0; i < n; ++i) z.segment<6>(6 * i) = m_particle_inv[i] * r.segment<6>(6 * i);
  for (std::size_t e = 0; e < m_edge_inv.size(); ++e) {
    const int o = 6 * n + 3 * static_cast<int>(e);
    z.segment<3>(o) = m_edge_inv[e] * r.segment<3>(o);
  }
  free.project(z);
}

void Preconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z,
                           const FreeDofs& free) const {
  z.resize(r.size());
  if (m_kind == Kind::rod_lines) {
    // B = Pi A Pi + (1 - Pi) maps the free subspace and its complement each to itself, so
    // B^-1 r projected equals B^-1 (Pi r) projected: r need not be projected first.
    // B^-1 = Q^T L^-T D^-1 L^-1 Q, Q the rod order, solved in the rod-ordered scratch vector.
    Eigen::VectorXd& y = m_lines->scratch;
    y = m_lines->order * r;
    m_lines->ldlt.matrixL().solveInPlace(y);
    y = m_lines->ldlt.vectorD().asDiagonal().inverse() * y;
    m_lines->ldlt.matrixU().solveInPlace(y);
    z = m_lines->order.transpose() * y;
  } else {
    jacobi(r, z, free);
  }
  if (m_kind != Kind::block_jacobi) m_coarse.add_correction(r, z);
  free.project(z);
}

std::size_t Preconditioner::memory_bytes() const {
  std::size_t bytes = m_particle_inv.size() * sizeof(Matrix6d) +
                      m_edge_inv.size() * sizeof(Eigen::Matrix3d) + m_coarse.memory_bytes();
  if (m_lines) {
    // L (values and row indices, column pointers), D, the rod-order permutation and the scratch.
    const auto& L = m_lines->ldlt.matrixL().nestedExpression();
    bytes += static_cast<std::size_t>(L.nonZeros()) * (sizeof(double) + sizeof(int)) +
             static_cast<std::size_t>(L.cols()) * (2 * sizeof(double) + 2 * sizeof(int));
  }
  return bytes;
}

}  // namespace pbdwood
