#include "pbdwood/constraints/rod_direct_solver.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/kernel_dispatch.hpp"
#include "pbdwood/constraints/lanes.hpp"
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

PBDWOOD_KERNEL void solve_rod_direct(RodSet& rods, int r, Particles& p, double dt,
                                     bool first_iteration) {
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
      lambda = first_iteration ? Eigen::Vector3d::Zero()
                               : Eigen::Vector3d(rods.lambda_ss.col(item.index));
    } else {
      const BendTwistConstraint& b = rods.bend_twist[item.index];
      double sign = 1;
      C = bend_twist_violation(edges.q[b.e0], edges.q[b.e1], b.rest_darboux, sign);
      const Eigen::Matrix3d half_Rt = (0.5 * sign) * edges.q[b.e0].toRotationMatrix().transpose();
      jac.add(n_particles + b.e0, edges.inv_inertia[b.e0], -half_Rt);
      jac.add(n_particles + b.e1, edges.inv_inertia[b.e1], half_Rt);
      ws.alpha_t[a] = b.compliance * inv_dt2;
      ws.sign[a] = sign;
      lambda = first_iteration ? Eigen::Vector3d::Zero()
                               : Eigen::Vector3d(rods.lambda_bt.col(item.index));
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
  if (!ws.matrix.factor()) {  // only if every body is fixed and every compliance zero
    for (int a = 0; a < m && first_iteration; ++a) {
      const RodChainItem item = rods.items[begin + a];
      (item.kind == RodChainItem::Kind::stretch_shear ? rods.lambda_ss : rods.lambda_bt)
          .col(item.index)
          .setZero();
    }
    return;
  }
  ws.matrix.solve(ws.rhs);

  // Multipliers and corrections dx = W J^T dlambda, with the Jacobians of the linearisation.
  for (int a = 0; a < m; ++a) {
    const RodChainItem item = rods.items[begin + a];
    const Eigen::Vector3d& dl = ws.rhs[a];
    auto lambda = (item.kind == RodChainItem::Kind::stretch_shear ? rods.lambda_ss : rods.lambda_bt)
                      .col(item.index);
    if (first_iteration)
      lambda = dl;
    else
      lambda += dl;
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

// ---------------------------------------------------------------------------------------------
// The batched solve: solve_rod_direct for kRodDirectBatch rods at once, one rod per SIMD lane
// (constraints/lanes.hpp). A rod's constraints sit on common positions (RodDirectBatches), so
// position a holds the same constraint kind in every lane and the blocks of the banded matrix
// have the same structure: for stretch-shear at a (Jacobians -J, +J for x0, x1 and Jq for its
// edge; J = R^T / l, Jq with rows -d2, d1, 0) and bend-twist at a (-H, +H for its two edges,
// H = sign R(q0)^T / 2), the bodies shared with the constraints at a-1 and a-2 are
//   SS(a)-BT(a-1): SS's edge = BT's e1,   block wq Jq H'^T
//   SS(a)-SS(a-2): SS's p0 = SS'.p1,      block -w0 J J'^T
//   BT(a)-SS(a-1): BT's e0 = SS's edge,   block -w0 H Jq'^T
//   BT(a)-BT(a-2): BT's e0 = BT'.e1,      block -w0 H H'^T
// (checked for every rod when the batches are planned; the scalar solve finds the same pairs by
// comparing dof ids). Padding positions have zero Jacobians, zero right-hand side and identity
// compliance, hence identity diagonal blocks, zero coupling and zero increments: the factor of a
// rod's own blocks is the scalar one (the padding adds exact zeros).
// ---------------------------------------------------------------------------------------------

namespace pbdwood {

RodDirectBatches plan_rod_direct_batches(const RodSet& rods) {
  using Kind = RodChainItem::Kind;
  RodDirectBatches plan;
  // Bodies of an item in the scalar solve's Jacobian order, as dof ids (edges offset by a large
  // constant here instead of the particle count: only equality matters).
  constexpr long kEdge = 1L << 40;
  auto bodies = [&](const RodChainItem& item, long(&out)[3]) {
    if (item.kind == Kind::stretch_shear) {
      const StretchShearConstraint& s = rods.stretch_shear[item.index];
      out[0] = s.p0, out[1] = s.p1, out[2] = kEdge + s.edge;
      return 3;
    }
    const BendTwistConstraint& b = rods.bend_twist[item.index];
    out[0] = kEdge + b.e0, out[1] = kEdge + b.e1, out[2] = -1;
    return 2;
  };
  struct Fit {
    int rod, shift, length;
  };
  std::vector<Fit> fit;
  const int n_rods = static_cast<int>(rods.item_offsets.size()) - 1;
  for (int r = 0; r < n_rods; ++r) {
    const int begin = rods.item_offsets[r], m = rods.item_offsets[r + 1] - begin;
    if (m == 0) continue;
    const int shift = rods.items[begin].kind == Kind::stretch_shear ? 1 : 0;
    bool regular = true;
    for (int t = 0; t < m && regular; ++t) {
      const RodChainItem& item = rods.items[begin + t];
      const bool ss = ((t + shift) & 1) != 0;
      regular = (item.kind == Kind::stretch_shear) == ss;
      long own[3];
      const int n_own = bodies(item, own);
      for (int k = 1; k <= 2 && regular && t - k >= 0; ++k) {
        long other[3];
        const int n_other = bodies(rods.items[begin + t - k], other);
        // The one shared body the batched blocks assume, as (own slot, other slot).
        const int want_u = ss ? (k == 1 ? 2 : 0) : 0, want_v = (ss || k == 2) ? 1 : 2;
        int shared = 0;
        for (int u = 0; u < n_own; ++u)
          for (int v = 0; v < n_other; ++v)
            if (own[u] == other[v]) {
              ++shared;
              regular = regular && u == want_u && v == want_v;
            }
        regular = regular && shared == 1;
      }
    }
    if (regular)
      fit.push_back({r, shift, m});
    else
      plan.scalar_rods.push_back(r);
  }
  // Longest first, so that the rods of a batch have similar lengths and pad little.
  std::stable_sort(fit.begin(), fit.end(), [](const Fit& a, const Fit& b) {
    return a.shift + a.length > b.shift + b.length;
  });
  for (std::size_t i = 0; i < fit.size(); i += kRodDirectBatch) {
    RodDirectBatches::Batch batch;
    batch.count = static_cast<int>(std::min<std::size_t>(kRodDirectBatch, fit.size() - i));
    for (int l = 0; l < batch.count; ++l) {
      const Fit& f = fit[i + l];
      batch.rod[l] = f.rod, batch.shift[l] = f.shift, batch.length[l] = f.length;
      batch.positions = std::max(batch.positions, f.shift + f.length);
    }
    plan.batches.push_back(batch);
  }
  plan.batches.shrink_to_fit();
  plan.scalar_rods.shrink_to_fit();
  return plan;
}

namespace {

using namespace lanes;
using vm = decltype(splat(0) > splat(0));  // lane mask of a comparison

/// One position of the batched solve, kLanes constraints (one per rod). alignas: the baseline
/// target gives a 32-byte vector type 16-byte alignment while the x86-64-v3/v4 clones assume 32 for
/// the same type (aligned AVX moves), so heap storage of lanes must ask for 32 explicitly.
struct alignas(32) Position {
  M3 J;         ///< SS: R^T / l (dC/dx1; dC/dx0 = -J); BT: sign R(q0)^T / 2 (dC/dtheta1; -J for 0)
  V3 jq0, jq1;  ///< SS: rows 0 and 1 of dC/dtheta of the edge (row 2 is zero)
  vd w0, w1, wq;      ///< SS: inverse masses of p0, p1, inverse inertia of the edge; BT: of e0, e1
  M3 L1, L2;          ///< factor blocks L(a, a-1), L(a, a-2)
  M3 inv;             ///< L(a, a)^-1, lower triangular (the upper triangle is not used)
  V3 b;               ///< right-hand side, then the forward, then the backward solution (dlambda)
  int index[kLanes];  ///< into stretch_shear or bend_twist; -1 for padding
  int body[3][kLanes];  ///< SS: p0, p1, edge; BT: e0, e1 (where index >= 0)
};

/// A B^T.
PBDWOOD_LANE M3 times_transpose(const M3& A, const M3& B) {
  M3 C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      C.m[r][c] = A.m[r][0] * B.m[c][0] + A.m[r][1] * B.m[c][1] + A.m[r][2] * B.m[c][2];
  return C;
}
/// A Li^T for a lower triangular Li (its zero upper triangle skipped).
PBDWOOD_LANE M3 times_lower_transpose(const M3& A, const M3& Li) {
  M3 C;
  for (int r = 0; r < 3; ++r) {
    C.m[r][0] = A.m[r][0] * Li.m[0][0];
    C.m[r][1] = A.m[r][0] * Li.m[1][0] + A.m[r][1] * Li.m[1][1];
    C.m[r][2] = A.m[r][0] * Li.m[2][0] + A.m[r][1] * Li.m[2][1] + A.m[r][2] * Li.m[2][2];
  }
  return C;
}
/// The lower triangle of D -= L L^T.
PBDWOOD_LANE void subtract_lower_gram(M3& D, const M3& L) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c <= r; ++c)
      D.m[r][c] -= L.m[r][0] * L.m[c][0] + L.m[r][1] * L.m[c][1] + L.m[r][2] * L.m[c][2];
}
/// Li v for a lower triangular Li.
PBDWOOD_LANE V3 lower_times(const M3& Li, const V3& v) {
  return {Li.m[0][0] * v.x, Li.m[1][0] * v.x + Li.m[1][1] * v.y,
          Li.m[2][0] * v.x + Li.m[2][1] * v.y + Li.m[2][2] * v.z};
}
/// Li^T v for a lower triangular Li.
PBDWOOD_LANE V3 lower_transpose_times(const M3& Li, const V3& v) {
  return {Li.m[0][0] * v.x + Li.m[1][0] * v.y + Li.m[2][0] * v.z,
          Li.m[1][1] * v.y + Li.m[2][1] * v.z, Li.m[2][2] * v.z};
}
/// cholesky3 lane-wise (its inverse factor only); `ok` is cleared in lanes that are not positive
/// definite.
PBDWOOD_LANE void cholesky3_inverse(const M3& D, M3& Li, vm& ok) {
  const vd d00 = D.m[0][0];
  ok &= d00 > 0.0;
  const vd l00 = sqrt(d00), i00 = 1.0 / l00;
  const vd l10 = D.m[1][0] * i00, l20 = D.m[2][0] * i00;
  const vd d11 = D.m[1][1] - l10 * l10;
  ok &= d11 > 0.0;
  const vd l11 = sqrt(d11), i11 = 1.0 / l11;
  const vd l21 = (D.m[2][1] - l20 * l10) * i11;
  const vd d22 = D.m[2][2] - l20 * l20 - l21 * l21;
  ok &= d22 > 0.0;
  const vd l22 = sqrt(d22), i22 = 1.0 / l22;
  const vd i10 = -l10 * i00 * i11;
  const vd i21 = -l21 * i11 * i22;
  const vd i20 = -(l20 * i00 + l21 * i10) * i22;
  Li.m[0][0] = i00, Li.m[1][0] = i10, Li.m[1][1] = i11;
  Li.m[2][0] = i20, Li.m[2][1] = i21, Li.m[2][2] = i22;
  Li.m[0][1] = Li.m[0][2] = Li.m[1][2] = splat(0);
}
PBDWOOD_LANE void load(V3& v, int l, const double* c) {
  v.x[l] = c[0], v.y[l] = c[1], v.z[l] = c[2];
}
PBDWOOD_LANE void load(Q4& q, int l, const Eigen::Quaterniond& e) {
  q.w[l] = e.w(), q.x[l] = e.x(), q.y[l] = e.y(), q.z[l] = e.z();
}
PBDWOOD_LANE void store(const V3& v, int l, double* c) {
  c[0] = v.x[l], c[1] = v.y[l], c[2] = v.z[l];
}
PBDWOOD_LANE void store(const Q4& q, int l, Eigen::Quaterniond& e) {
  e.w() = q.w[l], e.x() = q.x[l], e.y() = q.y[l], e.z() = q.z[l];
}
/// lambda += dlambda (lane l), or lambda = dlambda in the first iteration; a lane that was not
/// solved (`solved` false) leaves lambda as it was, zero in the first iteration.
PBDWOOD_LANE void update_multiplier(double* lambda, const V3& dl, int l, bool solved, bool first) {
  const double x = solved ? dl.x[l] : 0.0, y = solved ? dl.y[l] : 0.0, z = solved ? dl.z[l] : 0.0;
  if (first)
    lambda[0] = x, lambda[1] = y, lambda[2] = z;
  else
    lambda[0] += x, lambda[1] += y, lambda[2] += z;
}
/// Row r of M as a V3.
PBDWOOD_LANE V3 row(const M3& M, int r) { return {M.m[r][0], M.m[r][1], M.m[r][2]}; }

}  // namespace

PBDWOOD_KERNEL void solve_rods_direct_batch(RodSet& rods, const RodDirectBatches::Batch& batch,
                                            Particles& p, double dt, bool first_iteration) {
  thread_local std::vector<Position> ws;  // grows to the longest rod once, then is reused
  const int m = batch.positions;
  if (static_cast<int>(ws.size()) < m) ws.resize(m);
  RodEdges& edges = rods.edges;
  const vd inv_dt2 = splat(1.0 / (dt * dt));
  const vd zero = splat(0);
  vm ok = zero == zero;

  // Forward pass: constraint values and Jacobians (as in solve_rod_direct), the blocks of row a
  // of J W J^T + alpha~, its factorisation (BlockBandCholesky::factor) and the forward
  // substitution (the first half of BlockBandCholesky::solve), position after position.
  for (int a = 0; a < m; ++a) {
    Position& P = ws[a];
    const bool ss = (a & 1) != 0;
    vd active = zero;
    for (int l = 0; l < kLanes; ++l) {
      const int t = a - batch.shift[l];
      const bool real = l < batch.count && t >= 0 && t < batch.length[l];
      P.index[l] = real ? rods.items[rods.item_offsets[batch.rod[l]] + t].index : -1;
      active[l] = real ? 1.0 : 0.0;
    }
    const auto is_active = active != 0.0;
    V3 C, alpha_t, lambda = zero3();
    M3 D{}, A1{}, A2{};  // A1, A2 are read only where a >= 1, 2 (zeroed for the compiler)
    if (ss) {
      V3 x0 = zero3(), x1 = zero3(), compliance = zero3();
      Q4 q{splat(1), zero, zero, zero};
      vd rest_length = splat(1);
      P.w0 = P.w1 = P.wq = zero;
      for (int l = 0; l < kLanes; ++l) {
        const int k = P.index[l];
        if (k < 0) continue;
        const StretchShearConstraint& s = rods.stretch_shear[k];
        P.body[0][l] = s.p0, P.body[1][l] = s.p1, P.body[2][l] = s.edge;
        load(x0, l, &p.x(0, s.p0));
        load(x1, l, &p.x(0, s.p1));
        load(q, l, edges.q[s.edge]);
        if (!first_iteration) load(lambda, l, &rods.lambda_ss(0, k));
        load(compliance, l, s.compliance.data());
        P.w0[l] = p.inv_mass[s.p0], P.w1[l] = p.inv_mass[s.p1], P.wq[l] = edges.inv_inertia[s.edge];
        rest_length[l] = s.rest_length;
      }
      const vd inv_l = active / rest_length;  // 0 on padding: zero Jacobians
      const M3 R = rotation_matrix(q);
      C = inv_l * transpose_times(R, x1 - x0);  // stretch_shear_violation
      C.z = C.z - 1.0;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) P.J.m[r][c] = R.m[c][r] * inv_l;
      const V3 d1 = R.col(0), d2 = R.col(1);
      P.jq0 = active * V3{-d2.x, -d2.y, -d2.z};
      P.jq1 = active * d1;
      // Diagonal block: w0 J J^T + w1 J J^T + wq Jq Jq^T + alpha~ (lower triangle).
      const vd w01 = P.w0 + P.w1;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c <= r; ++c) D.m[r][c] = w01 * dot(row(P.J, r), row(P.J, c));
      D.m[0][0] += P.wq * dot(P.jq0, P.jq0);
      D.m[1][0] += P.wq * dot(P.jq1, P.jq0);
      D.m[1][1] += P.wq * dot(P.jq1, P.jq1);
      if (a >= 1) {  // bend-twist at a-1 through this edge (its e1): wq Jq H'^T
        const M3& H = ws[a - 1].J;
        for (int c = 0; c < 3; ++c) {
          A1.m[0][c] = P.wq * dot(P.jq0, row(H, c));
          A1.m[1][c] = P.wq * dot(P.jq1, row(H, c));
          A1.m[2][c] = zero;
        }
      }
      if (a >= 2) {  // stretch-shear at a-2 through p0 (its p1): w0 (-J) J'^T
        const M3 G = times_transpose(P.J, ws[a - 2].J);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) A2.m[r][c] = -(P.w0 * G.m[r][c]);
      }
      alpha_t = select(is_active, inv_dt2 * compliance, V3{splat(1), splat(1), splat(1)});
    } else {
      V3 rest = zero3(), compliance = zero3();
      Q4 q0{splat(1), zero, zero, zero}, q1 = q0;
      P.w0 = P.w1 = P.wq = zero;
      for (int l = 0; l < kLanes; ++l) {
        const int k = P.index[l];
        if (k < 0) continue;
        const BendTwistConstraint& bt = rods.bend_twist[k];
        P.body[0][l] = bt.e0, P.body[1][l] = bt.e1;
        load(q0, l, edges.q[bt.e0]);
        load(q1, l, edges.q[bt.e1]);
        if (!first_iteration) load(lambda, l, &rods.lambda_bt(0, k));
        load(rest, l, bt.rest_darboux.data());
        load(compliance, l, bt.compliance.data());
        P.w0[l] = edges.inv_inertia[bt.e0], P.w1[l] = edges.inv_inertia[bt.e1];
      }
      // bend_twist_violation: the w >= 0 representative of conj(q0) q1.
      const Q4 d = conjugate(q0) * q1;
      const vd sign = select(d.w >= 0.0, splat(1), splat(-1));
      C = sign * d.vec() - rest;
      const M3 R0 = rotation_matrix(q0);
      const vd half = (0.5 * sign) * active;  // 0 on padding: zero Jacobians
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) P.J.m[r][c] = half * R0.m[c][r];
      P.jq0 = P.jq1 = zero3();
      // Diagonal block: w0 H H^T + w1 H H^T + alpha~ (lower triangle).
      const vd w01 = P.w0 + P.w1;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c <= r; ++c) D.m[r][c] = w01 * dot(row(P.J, r), row(P.J, c));
      if (a >= 1) {  // stretch-shear at a-1 through e0 (its edge): w0 (-H) Jq'^T
        const Position& S = ws[a - 1];
        for (int r = 0; r < 3; ++r) {
          A1.m[r][0] = -(P.w0 * dot(row(P.J, r), S.jq0));
          A1.m[r][1] = -(P.w0 * dot(row(P.J, r), S.jq1));
          A1.m[r][2] = zero;
        }
      }
      if (a >= 2) {  // bend-twist at a-2 through e0 (its e1): w0 (-H) H'^T
        const M3 G = times_transpose(P.J, ws[a - 2].J);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) A2.m[r][c] = -(P.w0 * G.m[r][c]);
      }
      alpha_t = select(is_active, inv_dt2 * compliance, V3{splat(1), splat(1), splat(1)});
    }
    D.m[0][0] += alpha_t.x;
    D.m[1][1] += alpha_t.y;
    D.m[2][2] += alpha_t.z;
    // -C - alpha~ lambda; zero on padding.
    const V3 rhs = {-C.x - alpha_t.x * lambda.x, -C.y - alpha_t.y * lambda.y,
                    -C.z - alpha_t.z * lambda.z};
    V3 y = select(is_active, rhs, zero3());

    // Block row a of the factor (BlockBandCholesky::factor) and of the forward substitution.
    if (a >= 2) {
      P.L2 = times_lower_transpose(A2, ws[a - 2].inv);
      subtract_lower_gram(D, P.L2);
    }
    if (a >= 1) {
      M3 B = A1;
      if (a >= 2) {
        const M3 G = times_transpose(P.L2, ws[a - 1].L1);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) B.m[r][c] -= G.m[r][c];
      }
      P.L1 = times_lower_transpose(B, ws[a - 1].inv);
      subtract_lower_gram(D, P.L1);
    }
    cholesky3_inverse(D, P.inv, ok);
    if (a >= 1) y = y - P.L1 * ws[a - 1].b;
    if (a >= 2) y = y - P.L2 * ws[a - 2].b;
    P.b = lower_times(P.inv, y);
  }

  // Backward substitution (the second half of BlockBandCholesky::solve).
  for (int a = m - 1; a >= 0; --a) {
    Position& P = ws[a];
    V3 r = P.b;
    if (a + 1 < m) r = r - transpose_times(ws[a + 1].L1, ws[a + 1].b);
    if (a + 2 < m) r = r - transpose_times(ws[a + 2].L2, ws[a + 2].b);
    P.b = lower_transpose_times(P.inv, r);
  }

  // Multipliers and corrections dx = W J^T dlambda, in the scalar solve's order (item after item
  // along the rod, so that each edge's three rotations compose in the same order). A lane whose
  // matrix was not positive definite changes nothing (its multipliers stay zero in the first
  // iteration), as solve_rod_direct returns early.
  bool write[kLanes];
  for (int l = 0; l < kLanes; ++l) write[l] = ok[l] != 0;
  for (int a = 0; a < m; ++a) {
    const Position& P = ws[a];
    const V3& dl = P.b;
    const V3 g = transpose_times(P.J, dl);  // J^T dlambda
    const V3 w0g = P.w0 * g, d0 = {-w0g.x, -w0g.y, -w0g.z}, d1 = P.w1 * g;
    if ((a & 1) != 0) {
      const V3 dq = P.wq * (dl.x * P.jq0 + dl.y * P.jq1);
      V3 x0 = zero3(), x1 = zero3();
      Q4 q{splat(1), zero, zero, zero};
      for (int l = 0; l < kLanes; ++l) {
        if (P.index[l] < 0) continue;
        update_multiplier(&rods.lambda_ss(0, P.index[l]), dl, l, write[l], first_iteration);
        if (!write[l]) continue;
        load(x0, l, &p.x(0, P.body[0][l]));
        load(x1, l, &p.x(0, P.body[1][l]));
        load(q, l, edges.q[P.body[2][l]]);
      }
      x0 += d0;
      x1 += d1;
      q = select(P.wq > 0.0, rotated_by(q, dq), q);
      for (int l = 0; l < kLanes; ++l) {
        if (P.index[l] < 0 || !write[l]) continue;
        store(x0, l, &p.x(0, P.body[0][l]));
        store(x1, l, &p.x(0, P.body[1][l]));
        store(q, l, edges.q[P.body[2][l]]);
      }
    } else {
      Q4 q0{splat(1), zero, zero, zero}, q1 = q0;
      for (int l = 0; l < kLanes; ++l) {
        if (P.index[l] < 0) continue;
        update_multiplier(&rods.lambda_bt(0, P.index[l]), dl, l, write[l], first_iteration);
        if (!write[l]) continue;
        load(q0, l, edges.q[P.body[0][l]]);
        load(q1, l, edges.q[P.body[1][l]]);
      }
      q0 = select(P.w0 > 0.0, rotated_by(q0, d0), q0);
      q1 = select(P.w1 > 0.0, rotated_by(q1, d1), q1);
      for (int l = 0; l < kLanes; ++l) {
        if (P.index[l] < 0 || !write[l]) continue;
        store(q0, l, edges.q[P.body[0][l]]);
        store(q1, l, edges.q[P.body[1][l]]);
      }
    }
  }
}

}  // namespace pbdwood
