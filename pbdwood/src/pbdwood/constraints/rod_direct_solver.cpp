#include "pbdwood/constraints/rod_direct_solver.hpp"

#include <cmath>
#include <vector>

#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/kernel_dispatch.hpp"
#include "pbdwood/model/quaternion.hpp"

namespace pbdwood {

namespace {

/// Jacobian of one 3-vector constraint with respect to the (at most three) 3-dof bodies it
/// touches: dof ids are particles [0, N) and edges [N, N + E); w is the body's inverse mass.
struct Jacobian {
  int count = 0;
  int dof[3];
  double w[3];
  Eigen::Matrix3d J[3];
  void add(int d, double inv_mass, const Eigen::Matrix3d& block) {
    dof[count] = d;
    w[count] = inv_mass;
    J[count] = block;
    ++count;
  }
};

/// Cholesky factor L of a symmetric positive definite 3x3 matrix (its lower triangle is read) and
/// the inverse of L, in closed form (Golub and Van Loan, sec. 4.2.5, unrolled; the inverse of a
/// lower triangular matrix by forward substitution on the identity). False unless positive
/// definite.
[[gnu::always_inline]] inline bool cholesky3(const Eigen::Matrix3d& D, Eigen::Matrix3d& L,
                                             Eigen::Matrix3d& L_inv) {
  const double d00 = D(0, 0);
  if (!(d00 > 0)) return false;
  const double l00 = std::sqrt(d00), i00 = 1.0 / l00;
  const double l10 = D(1, 0) * i00, l20 = D(2, 0) * i00;
  const double d11 = D(1, 1) - l10 * l10;
  if (!(d11 > 0)) return false;
  const double l11 = std::sqrt(d11), i11 = 1.0 / l11;
  const double l21 = (D(2, 1) - l20 * l10) * i11;
  const double d22 = D(2, 2) - l20 * l20 - l21 * l21;
  if (!(d22 > 0)) return false;
  const double l22 = std::sqrt(d22), i22 = 1.0 / l22;
  L << l00, 0, 0, l10, l11, 0, l20, l21, l22;
  const double i10 = -l10 * i00 * i11;
  const double i21 = -l21 * i11 * i22;
  const double i20 = -(l20 * i00 + l21 * i10) * i22;
  L_inv << i00, 0, 0, i10, i11, 0, i20, i21, i22;
  return true;
}

/// Block Cholesky of a symmetric positive definite matrix with 3x3 blocks and block half-
/// bandwidth 2: A = L L^T, block row a of L holding L(a,a-2), L(a,a-1), L(a,a) (Golub and Van
/// Loan, Matrix Computations, 4th ed., sec. 4.3, blocked). The inverse of each diagonal block is
/// kept for the triangular solves.
class BlockBandCholesky {
 public:
  void resize(int blocks) {
    m_n = blocks;
    m_A.resize(3 * static_cast<std::size_t>(blocks));
    m_L.resize(3 * static_cast<std::size_t>(blocks));
    m_inv.resize(blocks);
  }
  /// A(a, a - k) for k = 0, 1, 2 (the lower blocks; A(a, a) must be symmetric).
  Eigen::Matrix3d& block(int a, int k) { return m_A[3 * static_cast<std::size_t>(a) + k]; }

  [[gnu::always_inline]] bool factor() {
    for (int a = 0; a < m_n; ++a) {
      Eigen::Matrix3d D = block(a, 0);
      if (a >= 2) {
        L(a, 2) = block(a, 2) * m_inv[a - 2].transpose();
        D.noalias() -= L(a, 2) * L(a, 2).transpose();
      }
      if (a >= 1) {
        Eigen::Matrix3d B = block(a, 1);
        if (a >= 2) B.noalias() -= L(a, 2) * L(a - 1, 1).transpose();
        L(a, 1) = B * m_inv[a - 1].transpose();
        D.noalias() -= L(a, 1) * L(a, 1).transpose();
      }
      if (!cholesky3(D, L(a, 0), m_inv[a])) return false;
    }
    return true;
  }
  /// Solves A x = b in place; b holds 3 entries per block.
  [[gnu::always_inline]] void solve(std::vector<Eigen::Vector3d>& b) const {
    for (int a = 0; a < m_n; ++a) {
      Eigen::Vector3d r = b[a];
      if (a >= 1) r.noalias() -= L(a, 1) * b[a - 1];
      if (a >= 2) r.noalias() -= L(a, 2) * b[a - 2];
      b[a] = m_inv[a] * r;
    }
    for (int a = m_n - 1; a >= 0; --a) {
      Eigen::Vector3d r = b[a];
      if (a + 1 < m_n) r.noalias() -= L(a + 1, 1).transpose() * b[a + 1];
      if (a + 2 < m_n) r.noalias() -= L(a + 2, 2).transpose() * b[a + 2];
      b[a] = m_inv[a].transpose() * r;
    }
  }

 private:
  Eigen::Matrix3d& L(int a, int k) { return m_L[3 * static_cast<std::size_t>(a) + k]; }
  const Eigen::Matrix3d& L(int a, int k) const { return m_L[3 * static_cast<std::size_t>(a) + k]; }
  int m_n = 0;
  std::vector<Eigen::Matrix3d> m_A, m_L, m_inv;
};

struct Workspace {
  std::vector<Jacobian> jac;
  std::vector<Eigen::Vector3d> alpha_t;
  std::vector<double> sign;
  std::vector<Eigen::Vector3d> rhs;
  BlockBandCholesky matrix;
};

}  // namespace

PBDWOOD_KERNEL void solve_rod_direct(RodSet& rods, int r, Particles& p, double dt) {
  thread_local Workspace ws;
  const int begin = rods.item_offsets[r], end = rods.item_offsets[r + 1];
  const int m = end - begin;
  if (m == 0) return;
  const int n_particles = p.size();
  RodEdges& edges = rods.edges;
  // resize, not assign: the workspace keeps its storage from rod to rod, and only count needs
  // resetting (the blocks are written before they are read).
  ws.jac.resize(m);
  for (Jacobian& jac : ws.jac) jac.count = 0;
  ws.alpha_t.resize(m);
  ws.sign.assign(m, 1.0);
  ws.rhs.resize(m);
  const double inv_dt2 = 1.0 / (dt * dt);

  // Constraint values, Jacobians and right-hand sides -C - alpha~ lambda.
  for (int a = 0; a < m; ++a) {
    const RodChainItem item = rods.items[begin + a];
    Jacobian& jac = ws.jac[a];
    Eigen::Vector3d C, lambda;
    if (item.kind == RodChainItem::Kind::stretch_shear) {
      const StretchShearConstraint& s = rods.stretch_shear[item.index];
      const Eigen::Matrix3d R = edges.q[s.edge].toRotationMatrix();
      C = stretch_shear_violation(p.x.col(s.p0), p.x.col(s.p1), R, s.rest_length);
      const Eigen::Matrix3d Rt_l = R.transpose() / s.rest_length;
      jac.add(s.p0, p.inv_mass[s.p0], -Rt_l);
      jac.add(s.p1, p.inv_mass[s.p1], Rt_l);
      // dC/dtheta = R^T [d3]x, whose row a is (d_a x d3)^T: rows -d2, d1, 0 (d3 x d3 = 0).
      Eigen::Matrix3d Jq;
      Jq.row(0) = -R.col(1).transpose();
      Jq.row(1) = R.col(0).transpose();
      Jq.row(2).setZero();
      jac.add(n_particles + s.edge, edges.inv_inertia[s.edge], Jq);
      ws.alpha_t[a] = s.compliance * inv_dt2;
      lambda = rods.lambda_ss.col(item.index);
    } else {
      const BendTwistConstraint& b = rods.bend_twist[item.index];
      double sign = 1;
      C = bend_twist_violation(edges.q[b.e0], edges.q[b.e1], b.rest_darboux, sign);
      const Eigen::Matrix3d half_Rt = (0.5 * sign) * edges.q[b.e0].toRotationMatrix().transpose();
      jac.add(n_particles + b.e0, edges.inv_inertia[b.e0], -half_Rt);
      jac.add(n_particles + b.e1, edges.inv_inertia[b.e1], half_Rt);
      ws.alpha_t[a] = b.compliance * inv_dt2;
      ws.sign[a] = sign;
      lambda = rods.lambda_bt.col(item.index);
    }
    ws.rhs[a] = -C - ws.alpha_t[a].cwiseProduct(lambda);
  }

  // Banded J W J^T + alpha~: block (a, b) sums J_a,d w_d J_b,d^T over the bodies d they share.
  ws.matrix.resize(m);
  for (int a = 0; a < m; ++a) {
    for (int k = 0; k <= 2; ++k) {
      Eigen::Matrix3d& block = ws.matrix.block(a, k);
      block.setZero();
      if (a - k < 0) continue;
      const Jacobian &ja = ws.jac[a], &jb = ws.jac[a - k];
      for (int u = 0; u < ja.count; ++u)
        for (int v = 0; v < jb.count; ++v)
          if (ja.dof[u] == jb.dof[v] && ja.w[u] > 0)
            block.noalias() += ja.w[u] * ja.J[u] * jb.J[v].transpose();
      if (k == 0) block.diagonal() += ws.alpha_t[a];
    }
  }
  if (!ws.matrix.factor()) return;  // only if every body is fixed and every compliance zero
  ws.matrix.solve(ws.rhs);

  // Multipliers and corrections dx = W J^T dlambda, with the Jacobians of the linearisation.
  for (int a = 0; a < m; ++a) {
    const RodChainItem item = rods.items[begin + a];
    const Eigen::Vector3d& dl = ws.rhs[a];
    if (item.kind == RodChainItem::Kind::stretch_shear)
      rods.lambda_ss.col(item.index) += dl;
    else
      rods.lambda_bt.col(item.index) += dl;
    const Jacobian& jac = ws.jac[a];
    for (int u = 0; u < jac.count; ++u) {
      if (jac.w[u] == 0) continue;
      const Eigen::Vector3d d = jac.w[u] * (jac.J[u].transpose() * dl);
      if (jac.dof[u] < n_particles)
        p.x.col(jac.dof[u]) += d;
      else
        rotate_by(edges.q[jac.dof[u] - n_particles], d);
    }
  }
}

}  // namespace pbdwood
