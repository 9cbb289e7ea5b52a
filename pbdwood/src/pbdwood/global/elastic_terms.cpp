#include "pbdwood/global/elastic_terms.hpp"

#include <omp.h>

#include <Eigen/LU>
#include <algorithm>
#include <cassert>

#include "pbdwood/constraints/rotation_extraction.hpp"
#include "pbdwood/global/dofs.hpp"
#include "pbdwood/model/quaternion.hpp"
#include "pbdwood/solver/colour_sweep.hpp"

namespace pbdwood {

namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

/// Terms per call of a colour sweep: enough to amortise the call, few enough to balance threads.
constexpr int kChunk = 32;

Matrix3d cross_matrix(const Vector3d& v) {
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// --- Rods ------------------------------------------------------------------------------------

struct StretchShearTerm {
  Matrix3d R;
  Vector3d d;  ///< (x1 - x0) / l
  double inv_length;
  StretchShearTerm(const Model& m, const StretchShearConstraint& s)
      : R(m.rods.edges.q[s.edge].toRotationMatrix()),
        d((m.particles.x.col(s.p1) - m.particles.x.col(s.p0)) / s.rest_length),
        inv_length(1.0 / s.rest_length) {}
  /// C = R^T (x1 - x0) / l - e3; dC = R^T ((dx1 - dx0) / l + d x dtheta_e).
  Vector3d violation() const { return R.transpose() * d - Vector3d::UnitZ(); }
  Vector3d apply(const Vector3d& dx0, const Vector3d& dx1, const Vector3d& dth) const {
    return R.transpose() * ((dx1 - dx0) * inv_length + d.cross(dth));
  }
  /// J^T z scattered: x0 -= R z / l, x1 += R z / l, theta_e += R z x d.
  template <class Out>
  void scatter(const Vector3d& z, Out& out, int x0, int x1, int e) const {
    const Vector3d Rz = R * z;
    out.template segment<3>(x1) += Rz * inv_length;
    out.template segment<3>(x0) -= Rz * inv_length;
    out.template segment<3>(e) += Rz.cross(d);
  }
};

struct BendTwistTerm {
  Matrix3d B;  ///< dC/dtheta1 = -dC/dtheta0
  Vector3d C;
  BendTwistTerm(const Model& m, const BendTwistConstraint& b) {
    const Quaterniond& q0 = m.rods.edges.q[b.e0];
    const Quaterniond D = q0.conjugate() * m.rods.edges.q[b.e1];
    const double s = D.w() >= 0 ? 1.0 : -1.0;
    C = s * D.vec() - b.rest_darboux;
    // d Im(conj(q0) q1) = Im((u, 0) D) = (D_w 1 - [D_v]x) u with u = R(q0)^T (dth1 - dth0) / 2.
    B = (0.5 * s) * (D.w() * Matrix3d::Identity() - cross_matrix(D.vec())) *
        q0.toRotationMatrix().transpose();
  }
};

struct CouplingTerm {
  Matrix3d Jp, Je;  ///< dtheta / dtheta_p, dtheta / dtheta_e
  Vector3d theta;
  CouplingTerm(const Model& m, const CouplingConstraint& c) {
    const Quaterniond D =
        m.particles.q[c.particle] * c.rest_relative * m.rods.edges.q[c.edge].conjugate();
    theta = (D.w() >= 0 ? 2.0 : -2.0) * D.vec();  // rotation_difference(q_p r0, q_e)
    Jp = rotation_difference_jacobian_a(D);
    Je = rotation_difference_jacobian_b(D);
  }
};

// --- Shape matching --------------------------------------------------------------------------

/// One group's members and frame at the current state, gathered once per evaluation.
struct GroupTerm {
  int n = 0;
  int index[kMaxGroupMembers];
  double mass[kMaxGroupMembers], inertia[kMaxGroupMembers];
  Vector3d y[kMaxGroupMembers];  ///< x_i - c
  Vector3d r[kMaxGroupMembers];  ///< rest offsets
  double total_mass = 0;
  Matrix3d R, Q, t_inv;
  Quaterniond rotation;
  Vector3d kappa;
  double kappa_q = 0;

  GroupTerm(const Model& m, const GroupLinearisation& lin, int g) {
    const ShapeMatchingGroups& G = m.groups;
    const Particles& p = m.particles;
    const int b = G.offsets[g];
    n = G.end(g) - b;
    assert(n <= kMaxGroupMembers);
    const Vector3d c = lin.centroid.col(g);
    for (int j = 0; j < n; ++j) {
      const int i = G.members[b + j];
      index[j] = i;
      mass[j] = p.mass[i];
      inertia[j] = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
      y[j] = p.x.col(i) - c;
      r[j] = G.rest_offset(p.rest_x, g, b + j);
      total_mass += mass[j];
    }
    rotation = G.rotation[g];
    R = rotation.toRotationMatrix();
    Q = (rotation * G.rest_frame[g]).toRotationMatrix();
    const GroupLinearisation::Frame& f = lin.frames[g];
    t_inv = R.transpose() * f.t_inv_world * R;
    kappa = G.kappa.col(g);
    kappa_q = kappa.mean();
  }
};

/// The group's polar rotation and linearisation data; returns the mass centre.
Vector3d linearise_group(Model& m, int g, Matrix3d& t_inv) {
  ShapeMatchingGroups& G = m.groups;
  const Particles& p = m.particles;
  const Vector3d c0 = G.rest_centroid.col(g);
  Matrix3d A = Matrix3d::Zero();
  Vector3d c = Vector3d::Zero();
  double M = 0;
  for (int k = G.offsets[g]; k < G.end(g); ++k) {
    const int i = G.members[k];
    const double mi = p.mass[i];
    // sum m r = 0, so A = sum m (x - c) r^T = sum m x r^T.
    A.noalias() += (mi * p.x.col(i)) * (p.rest_x.col(i) - c0).transpose();
    A.noalias() += (0.2 * mi * p.radius[i] * p.radius[i]) * p.q[i].toRotationMatrix();
    c += mi * p.x.col(i);
    M += mi;
  }
  Quaterniond& q = G.rotation[g];
  extract_rotation(A, q, 8);
  // Newton on skew(R^T A) = 0: with R <- R exp([w]x), skew(R^T A) changes by -[T w]x / 2, T =
  // tr(S) 1 - S (S the symmetric part of R^T A); quadratic convergence from the warm start.
  const double scale = A.norm();
  Matrix3d T;
  for (int it = 0; it < 4; ++it) {
    const Matrix3d S = q.toRotationMatrix().transpose() * A;
    const Vector3d v(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
    const Matrix3d Ssym = 0.5 * (S + S.transpose());
    T = Ssym.trace() * Matrix3d::Identity() - Ssym;
    if (v.norm() <= 1e-14 * scale) break;
    q = (q * exp_rotation(T.inverse() * v)).normalized();
  }
  const Matrix3d S = q.toRotationMatrix().transpose() * A;
  const Matrix3d Ssym = 0.5 * (S + S.transpose());
  t_inv = (Ssym.trace() * Matrix3d::Identity() - Ssym).inverse();
  return c / M;
}

double group_energy(const Model& m, int g) {
  const ShapeMatchingGroups& G = m.groups;
  const Particles& p = m.particles;
  const Quaterniond& rot = G.rotation[g];
  const Matrix3d R = rot.toRotationMatrix();
  const Matrix3d Q = (rot * G.rest_frame[g]).toRotationMatrix();
  const Vector3d kappa = G.kappa.col(g);
  const double kappa_q = kappa.mean();
  Vector3d c = Vector3d::Zero();
  double M = 0;
  for (int k = G.offsets[g]; k < G.end(g); ++k) {
    c += p.mass[G.members[k]] * p.x.col(G.members[k]);
    M += p.mass[G.members[k]];
  }
  c /= M;
  double e = 0;
  for (int k = G.offsets[g]; k < G.end(g); ++k) {
    const int i = G.members[k];
    const Vector3d C = Q.transpose() * (p.x.col(i) - c - R * G.rest_offset(p.rest_x, g, k));
    e += 0.5 * p.mass[i] * kappa.dot(C.cwiseAbs2());
    const double inertia = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    e += 0.5 * inertia * kappa_q * rotation_difference(rot, p.q[i]).squaredNorm();
  }
  return e;
}

void group_gradient(const Model& m, const GroupLinearisation& lin, int g, Eigen::VectorXd& out) {
  const ShapeMatchingGroups& G = m.groups;
  const Particles& p = m.particles;
  const int first = G.offsets[g], n = G.end(g) - first;
  const GroupLinearisation::Frame& f = lin.frames[g];
  const Matrix3d& R = f.R;
  const Vector3d c = lin.centroid.col(g), c0 = G.rest_centroid.col(g);
  const Quaterniond& rotation = G.rotation[g];
  int index[kMaxGroupMembers];
  Vector3d gx[kMaxGroupMembers], gth[kMaxGroupMembers], Rr[kMaxGroupMembers];
  Quaterniond D[kMaxGroupMembers];
  Vector3d gc = Vector3d::Zero(), gw = Vector3d::Zero();
  for (int j = 0; j < n; ++j) {
    const int i = index[j] = G.members[first + j];
    const Vector3d y = p.x.col(i) - c;
    Rr[j] = R * (p.rest_x.col(i) - c0);
    // Q diag(m kappa) C with C = Q^T (y - R r): m K (y - R r).
    const Vector3d Qz = p.mass[i] * (f.K * (y - Rr[j]));
    gx[j] = Qz;
    gc -= Qz;
    gw += Qz.cross(y);
    // D = R conj(q_j), on its w >= 0 representative; theta = 2 Im D. The Jacobians' transposes
    // (rotation_difference_jacobian_a, _b) applied to zq: s (D_w zq + D_v x zq) to the group's
    // turn, -s (D_w zq - D_v x zq) to the member's.
    D[j] = rotation * p.q[i].conjugate();
    if (D[j].w() < 0) D[j].coeffs() = -D[j].coeffs();
    const Vector3d zq = (2 * lin.inertia[i] * f.kappa_q) * D[j].vec();
    const Vector3d dz = D[j].vec().cross(zq);
    gth[j] = dz - D[j].w() * zq;
    gw += D[j].w() * zq + dz;
  }
  // Through the centroid (dc = sum m dx / M) and the polar rotation (see the header). The
  // orientation term's dA turns R through G_j = tr(N) 1 - N, N = R^T R(q_j): with v = R gomega,
  // R G_j^T gomega = tr(N) v - R R(q_j)^T v, tr(N) = 4 D_w^2 - 1 and R R(q_j)^T = R(D).
  const Vector3d v = f.t_inv_world * gw;
  gc *= f.inv_mass;
  for (int j = 0; j < n; ++j) {
    const int i = index[j];
    gx[j] += p.mass[i] * (gc + v.cross(Rr[j]));
    const double trN = 4 * D[j].w() * D[j].w() - 1;
    gth[j] += (0.5 * lin.inertia[i]) * (trN * v - D[j] * v);
    out.segment<3>(DofLayout::x(i)) += gx[j];
    out.segment<3>(DofLayout::theta(i)) += gth[j];
  }
}

void group_hessian_product(const Model& m, const GroupLinearisation& lin, int g,
                           const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  // The Jacobian of the header in world axes, with the group's constant matrices folded:
  // K = Q diag(kappa) Q^T, T^-1 in world axes R T^-1 R^T, so that per member
  //   dw = T^-1 sum (m (R r) x dx + I dtheta),   Q z = m K (dx - dc + y x dw),
  // and the transpose gives back through the same matrices (r x R^T dx = R^T ((R r) x dx)).
  const ShapeMatchingGroups& G = m.groups;
  const Particles& p = m.particles;
  const int first = G.offsets[g], n = G.end(g) - first;
  const GroupLinearisation::Frame& f = lin.frames[g];
  const Matrix3d& R = f.R;
  const Vector3d c = lin.centroid.col(g), c0 = G.rest_centroid.col(g);
  int index[kMaxGroupMembers];
  Vector3d dx[kMaxGroupMembers], dth[kMaxGroupMembers], Rr[kMaxGroupMembers];
  Vector3d dc = Vector3d::Zero(), b = Vector3d::Zero();
  for (int j = 0; j < n; ++j) {
    const int i = index[j] = G.members[first + j];
    dx[j] = v.segment<3>(DofLayout::x(i));
    dth[j] = v.segment<3>(DofLayout::theta(i));
    Rr[j] = R * (p.rest_x.col(i) - c0);
    dc += p.mass[i] * dx[j];
    b += p.mass[i] * Rr[j].cross(dx[j]) + lin.inertia[i] * dth[j];
  }
  dc *= f.inv_mass;
  const Vector3d dw = f.t_inv_world * b;
  Vector3d gc = Vector3d::Zero(), gw = Vector3d::Zero();
  for (int j = 0; j < n; ++j) {
    const int i = index[j];
    const Vector3d y = p.x.col(i) - c;
    const Vector3d Qz = p.mass[i] * (f.K * (dx[j] - dc + y.cross(dw)));
    dx[j] = Qz;  // reused as the output
    gc -= Qz;
    gw += Qz.cross(y);
    const Vector3d zq = (lin.inertia[i] * f.kappa_q) * (dw - dth[j]);
    dth[j] = -zq;
    gw += zq;
  }
  const Vector3d gomega = f.t_inv_world * gw;
  gc *= f.inv_mass;
  for (int j = 0; j < n; ++j) {
    const int i = index[j];
    out.segment<3>(DofLayout::x(i)) += dx[j] + p.mass[i] * (gc + gomega.cross(Rr[j]));
    out.segment<3>(DofLayout::theta(i)) += dth[j] + lin.inertia[i] * gomega;
  }
}

void group_diagonal_blocks(const Model& m, const GroupLinearisation& lin, int g,
                           std::vector<Matrix6d>& blocks) {
  // Column block of member j in the Jacobian of the Hessian product above: its position moves
  // the rotation by Kx = R T^-1 m_j [r_j]x R^T and the centroid by m_j / M; its orientation turns
  // it by Kth = R T^-1 I_j R^T. With W_i = m_i Q diag(kappa) Q^T, S1 = sum W_i [y_i]x = 0
  // (sum m y = 0) and S2 = sum [y_i]x^T W_i [y_i]x, the 6x6 block J_j^T W J_j is closed-form.
  const GroupTerm t(m, lin, g);
  const Matrix3d Wk = t.Q * t.kappa.asDiagonal() * t.Q.transpose();
  Matrix3d S2 = Matrix3d::Zero();
  double Iq = 0;
  for (int j = 0; j < t.n; ++j) {
    const Matrix3d Y = cross_matrix(t.y[j]);
    S2.noalias() += t.mass[j] * (Y.transpose() * Wk * Y);
    Iq += t.inertia[j] * t.kappa_q;
  }
  const Matrix3d S0 = t.total_mass * Wk;
  const Matrix3d I3 = Matrix3d::Identity();
  const Matrix3d RT = t.R * t.t_inv;
  for (int j = 0; j < t.n; ++j) {
    const double a = t.mass[j] / t.total_mass;
    const Matrix3d Wj = t.mass[j] * Wk;
    const Matrix3d WY = Wj * cross_matrix(t.y[j]);
    const Matrix3d Kx = RT * (t.mass[j] * cross_matrix(t.r[j])) * t.R.transpose();
    const Matrix3d Kth = RT * t.inertia[j] * t.R.transpose();
    const double iq = t.inertia[j] * t.kappa_q;
    const Matrix3d X = WY * Kx;
    Matrix6d B;
    B.topLeftCorner<3, 3>() = Wj * (1 - 2 * a) + a * a * S0 + X + X.transpose() +
                              Kx.transpose() * S2 * Kx + Iq * Kx.transpose() * Kx;
    B.bottomRightCorner<3, 3>() = Kth.transpose() * S2 * Kth + Iq * Kth.transpose() * Kth -
                                  iq * (Kth + Kth.transpose()) + iq * I3;
    const Matrix3d XT =
        WY * Kth + Kx.transpose() * S2 * Kth + Iq * Kx.transpose() * Kth - iq * Kx.transpose();
    B.topRightCorner<3, 3>() = XT;
    B.bottomLeftCorner<3, 3>() = XT.transpose();
    blocks[t.index[j]] += B;
  }
}

/// Calls term(g, out) for every group in spatial order (lin.order), inside a parallel region:
/// thread t takes the t-th contiguous share, the first writing into `out`, the others into their
/// own buffers, summed into `out` at the end. The groups' colouring would avoid the buffers, but
/// a colour spans the whole body, so every colour would stream the whole model through the cache
/// (the 80 k beam's Hessian product took twice as long per particle as the 10 k one's).
template <class Term>
void sweep_groups(const GroupLinearisation& lin, Eigen::VectorXd& out, Term&& term) {
#pragma omp barrier
  const int threads = omp_get_num_threads(), t = omp_get_thread_num();
#pragma omp single
  lin.thread_out.resize(threads - 1);
  Eigen::VectorXd& mine = t == 0 ? out : lin.thread_out[t - 1];
  if (t > 0) mine.setZero(out.size());
  const int ng = static_cast<int>(lin.order.size());
  const int first = static_cast<int>(static_cast<long>(ng) * t / threads);
  const int last = static_cast<int>(static_cast<long>(ng) * (t + 1) / threads);
  for (int k = first; k < last; ++k) term(lin.order[k], mine);
#pragma omp barrier
  if (threads > 1) {
    const int n = static_cast<int>(out.size());
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i)
      for (int u = 0; u < threads - 1; ++u) out[i] += lin.thread_out[u][i];
  }
}

}  // namespace

void linearise_groups(Model& m, GroupLinearisation& lin, bool parallel) {
  const int ng = m.groups.size();
  const Particles& p = m.particles;
  lin.centroid.resize(3, ng);
  lin.frames.resize(ng);
  if (lin.inertia.size() != p.size())
    lin.inertia = 0.4 * p.mass.array() * p.radius.array().square();
  if (static_cast<int>(lin.order.size()) != ng) {
    // By the particle each group is built around: the lattice order, so neighbours are near.
    lin.order.resize(ng);
    for (int g = 0; g < ng; ++g) lin.order[g] = g;
    std::sort(lin.order.begin(), lin.order.end(),
              [&](int a, int b) { return m.groups.centre[a] < m.groups.centre[b]; });
  }
#pragma omp parallel for schedule(static) if (parallel)
  for (int g = 0; g < ng; ++g) {
    Matrix3d t_inv;
    lin.centroid.col(g) = linearise_group(m, g, t_inv);
    const ShapeMatchingGroups& G = m.groups;
    GroupLinearisation::Frame& f = lin.frames[g];
    f.R = G.rotation[g].toRotationMatrix();
    const Matrix3d& R = f.R;
    const Matrix3d Q = (G.rotation[g] * G.rest_frame[g]).toRotationMatrix();
    f.K = Q * G.kappa.col(g).asDiagonal() * Q.transpose();
    f.t_inv_world = R * t_inv * R.transpose();
    f.kappa_q = G.kappa.col(g).mean();
    double M = 0;
    for (int k = G.offsets[g]; k < G.end(g); ++k) M += p.mass[G.members[k]];
    f.inv_mass = 1.0 / M;
  }
}

double elastic_energy(const Model& m, bool parallel) {
  const RodSet& rods = m.rods;
  double e = 0;
  const int nss = static_cast<int>(rods.stretch_shear.size());
  const int nbt = static_cast<int>(rods.bend_twist.size());
  const int nc = static_cast<int>(rods.coupling.size());
  const int ng = m.groups.size();
#pragma omp parallel if (parallel)
  {
#pragma omp for schedule(static) reduction(+ : e) nowait
    for (int k = 0; k < nss; ++k) {
      if (!rods.active(rods.stretch_shear[k])) continue;
      const StretchShearTerm t(m, rods.stretch_shear[k]);
      e += 0.5 * (t.violation().array().square() / rods.stretch_shear[k].compliance.array()).sum();
    }
#pragma omp for schedule(static) reduction(+ : e) nowait
    for (int k = 0; k < nbt; ++k) {
      if (!rods.active(rods.bend_twist[k])) continue;
      const BendTwistTerm t(m, rods.bend_twist[k]);
      e += 0.5 * (t.C.array().square() / rods.bend_twist[k].compliance.array()).sum();
    }
#pragma omp for schedule(static) reduction(+ : e) nowait
    for (int k = 0; k < nc; ++k) {
      const CouplingConstraint& c = rods.coupling[k];
      if (!rods.active(c)) continue;
      const Vector3d theta =
          rotation_difference(m.particles.q[c.particle] * c.rest_relative, m.rods.edges.q[c.edge]);
      e += 0.5 * theta.squaredNorm() / c.compliance;
    }
#pragma omp for schedule(static) reduction(+ : e)
    for (int g = 0; g < ng; ++g) e += group_energy(m, g);
  }
  return e;
}

void add_elastic_gradient(const Model& m, const GroupLinearisation& lin, Eigen::VectorXd& g,
                          bool parallel) {
  const RodSet& rods = m.rods;
  const DofLayout dofs(m);
#pragma omp parallel if (parallel)
  {
    sweep_colours(rods.ss_colours, kChunk, [&](int first, int last) {
      for (int k = first; k < last; ++k) {
        const StretchShearConstraint& s = rods.stretch_shear[k];
        if (!rods.active(s)) continue;
        const StretchShearTerm t(m, s);
        const Vector3d z = t.violation().cwiseQuotient(s.compliance);
        t.scatter(z, g, DofLayout::x(s.p0), DofLayout::x(s.p1), dofs.edge(s.edge));
      }
    });
    sweep_colours(rods.bt_colours, kChunk, [&](int first, int last) {
      for (int k = first; k < last; ++k) {
        const BendTwistConstraint& b = rods.bend_twist[k];
        if (!rods.active(b)) continue;
        const BendTwistTerm t(m, b);
        const Vector3d Bz = t.B.transpose() * t.C.cwiseQuotient(b.compliance);
        g.segment<3>(dofs.edge(b.e1)) += Bz;
        g.segment<3>(dofs.edge(b.e0)) -= Bz;
      }
    });
    sweep_colours(rods.c_colours, kChunk, [&](int first, int last) {
      for (int k = first; k < last; ++k) {
        const CouplingConstraint& c = rods.coupling[k];
        if (!rods.active(c)) continue;
        const CouplingTerm t(m, c);
        const Vector3d z = t.theta / c.compliance;
        g.segment<3>(DofLayout::theta(c.particle)) += t.Jp.transpose() * z;
        g.segment<3>(dofs.edge(c.edge)) += t.Je.transpose() * z;
      }
    });
    sweep_groups(lin, g, [&](int k, Eigen::VectorXd& o) { group_gradient(m, lin, k, o); });
  }
}

void add_elastic_hessian_product(const Model& m, const GroupLinearisation& lin,
                                 const Eigen::VectorXd& v, Eigen::VectorXd& out, bool parallel) {
  const RodSet& rods = m.rods;
  const DofLayout dofs(m);
#pragma omp parallel if (parallel)
  {
    sweep_colours(rods.ss_colours, kChunk, [&](int first, int last) {
      for (int k = first; k < last; ++k) {
        const StretchShearConstraint& s = rods.stretch_shear[k];
        if (!rods.active(s)) continue;
        const StretchShearTerm t(m, s);
        const int x0 = DofLayout::x(s.p0), x1 = DofLayout::x(s.p1), e = dofs.edge(s.edge);
        const Vector3d dC = t.apply(v.segment<3>(x0), v.segment<3>(x1), v.segment<3>(e));
        t.scatter(dC.cwiseQuotient(s.compliance), out, x0, x1, e);
      }
    });
    sweep_colours(rods.bt_colours, kChunk, [&](int first, int last) {
      for (int k = first; k < last; ++k) {
        const BendTwistConstraint& b = rods.bend_twist[k];
        if (!rods.active(b)) continue;
        const BendTwistTerm t(m, b);
        const int e0 = dofs.edge(b.e0), e1 = dofs.edge(b.e1);
        const Vector3d dC = t.B * (v.segment<3>(e1) - v.segment<3>(e0));
        const Vector3d Bz = t.B.transpose() * dC.cwiseQuotient(b.compliance);
        out.segment<3>(e1) += Bz;
        out.segment<3>(e0) -= Bz;
      }
    });
    sweep_colours(rods.c_colours, kChunk, [&](int first, int last) {
      for (int k = first; k < last; ++k) {
        const CouplingConstraint& c = rods.coupling[k];
        if (!rods.active(c)) continue;
        const CouplingTerm t(m, c);
        const int tp = DofLayout::theta(c.particle), te = dofs.edge(c.edge);
        const Vector3d z = (t.Jp * v.segment<3>(tp) + t.Je * v.segment<3>(te)) / c.compliance;
        out.segment<3>(tp) += t.Jp.transpose() * z;
        out.segment<3>(te) += t.Je.transpose() * z;
      }
    });
    sweep_groups(lin, out,
                 [&](int k, Eigen::VectorXd& o) { group_hessian_product(m, lin, k, v, o); });
  }
}

void add_elastic_diagonal_blocks(const Model& m, const GroupLinearisation& lin,
                                 std::vector<Matrix6d>& particle_blocks,
                                 std::vector<Eigen::Matrix3d>& edge_blocks) {
  const RodSet& rods = m.rods;
  for (const StretchShearConstraint& s : rods.stretch_shear) {
    if (!rods.active(s)) continue;
    const StretchShearTerm t(m, s);
    const Matrix3d W = s.compliance.cwiseInverse().asDiagonal();
    const Matrix3d Bx = (t.inv_length * t.inv_length) * (t.R * W * t.R.transpose());
    particle_blocks[s.p0].topLeftCorner<3, 3>() += Bx;
    particle_blocks[s.p1].topLeftCorner<3, 3>() += Bx;
    const Matrix3d Jt = t.R.transpose() * cross_matrix(t.d);
    edge_blocks[s.edge] += Jt.transpose() * W * Jt;
  }
  for (const BendTwistConstraint& b : rods.bend_twist) {
    if (!rods.active(b)) continue;
    const BendTwistTerm t(m, b);
    const Matrix3d H = t.B.transpose() * b.compliance.cwiseInverse().asDiagonal() * t.B;
    edge_blocks[b.e0] += H;
    edge_blocks[b.e1] += H;
  }
  for (const CouplingConstraint& c : rods.coupling) {
    if (!rods.active(c)) continue;
    const CouplingTerm t(m, c);
    particle_blocks[c.particle].bottomRightCorner<3, 3>() += t.Jp.transpose() * t.Jp / c.compliance;
    edge_blocks[c.edge] += t.Je.transpose() * t.Je / c.compliance;
  }
  for (int g = 0; g < m.groups.size(); ++g) group_diagonal_blocks(m, lin, g, particle_blocks);
}

namespace {

void add_block(std::vector<Eigen::Triplet<double>>& t, int row, int col, const Matrix3d& B) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      t.emplace_back(row + r, col + c, B(r, c));
      t.emplace_back(col + c, row + r, B(r, c));
    }
}

}  // namespace

void add_rod_off_diagonal_blocks(const Model& m, std::vector<Eigen::Triplet<double>>& triplets,
                                 bool couplings) {
  const RodSet& rods = m.rods;
  const DofLayout dofs(m);
  for (const StretchShearConstraint& s : rods.stretch_shear) {
    if (!rods.active(s)) continue;
    // J = [-R^T / l, R^T / l, R^T [d]x] on (x0, x1, theta_e).
    const StretchShearTerm t(m, s);
    const Matrix3d W = s.compliance.cwiseInverse().asDiagonal();
    const Matrix3d J0 = -t.inv_length * t.R.transpose(), J1 = -J0;
    const Matrix3d Je = t.R.transpose() * cross_matrix(t.d);
    add_block(triplets, DofLayout::x(s.p0), DofLayout::x(s.p1), J0.transpose() * W * J1);
    add_block(triplets, DofLayout::x(s.p0), dofs.edge(s.edge), J0.transpose() * W * Je);
    add_block(triplets, DofLayout::x(s.p1), dofs.edge(s.edge), J1.transpose() * W * Je);
  }
  for (const BendTwistConstraint& b : rods.bend_twist) {
    if (!rods.active(b)) continue;
    const BendTwistTerm t(m, b);
    add_block(triplets, dofs.edge(b.e0), dofs.edge(b.e1),
              -(t.B.transpose() * b.compliance.cwiseInverse().asDiagonal() * t.B));
  }
  for (const CouplingConstraint& c : rods.coupling) {
    if (!rods.active(c)) continue;
    if (!couplings) break;
    const CouplingTerm t(m, c);
    add_block(triplets, DofLayout::theta(c.particle), dofs.edge(c.edge),
              t.Jp.transpose() * t.Je / c.compliance);
  }
}

}  // namespace pbdwood
