#include "pbdwood/global/global_solver.hpp"

#include <algorithm>
#include <cmath>

#include "pbdwood/model/quaternion.hpp"

namespace pbdwood {

GlobalSolver::GlobalSolver(Model& model, GlobalSettings settings, bool parallel)
    : m_model(model),
      m_settings(settings),
      m_parallel(parallel),
      m_dofs(model),
      m_free(model),
      m_precond(settings.preconditioner, settings.block_cells, settings.affine_blocks) {
  m_roller_count = m_free.sliding.size();
  m_length_scale = model.cell_size.maxCoeff() > 0 ? model.cell_size.minCoeff() : 1.0;
  m_handle_force.assign(model.handles.size(), Eigen::Vector3d::Zero());
}

void GlobalSolver::save_state() {
  m_x_saved = m_model.particles.x;
  m_q_saved = m_model.particles.q;
  m_edge_saved = m_model.rods.edges.q;
  m_rot_saved = m_model.groups.rotation;
}

void GlobalSolver::restore_state() {
  m_model.particles.x = m_x_saved;
  m_model.particles.q = m_q_saved;
  m_model.rods.edges.q = m_edge_saved;
  m_model.groups.rotation = m_rot_saved;
}

double GlobalSolver::objective(double h) const {
  const Particles& p = m_model.particles;
  const RodEdges& edges = m_model.rods.edges;
  double phi = elastic_energy(m_model, m_parallel);
  const double inv_h2 = h > 0 ? 1.0 / (h * h) : 0.0;
  for (int i = 0; i < p.size(); ++i) {
    if (m_free.position[i]) {
      if (inv_h2 > 0)
        phi += 0.5 * inv_h2 * p.mass[i] * (p.x.col(i) - m_x_pred.col(i)).squaredNorm();
      phi -= (p.force.col(i) + p.mass[i] * m_model.gravity).dot(p.x.col(i));
    }
    if (m_free.rotation[i] && inv_h2 > 0) {
      phi +=
          0.5 * inv_h2 * m_lin.inertia[i] * rotation_difference(p.q[i], m_q_pred[i]).squaredNorm();
    }
  }
  for (int e = 0; e < edges.size(); ++e) {
    if (!m_free.edge[e]) continue;
    const Eigen::Vector3d theta = rotation_difference(edges.q[e], edges.q_prev[e]);
    if (inv_h2 > 0) {
      phi += 0.5 * inv_h2 * edges.inertia[e] *
             rotation_difference(edges.q[e], m_edge_pred[e]).squaredNorm();
    }
    phi -= edges.torque.col(e).dot(theta);
  }
  return phi;
}

void GlobalSolver::gradient(double h, Eigen::VectorXd& g, double* scale) {
  const Particles& p = m_model.particles;
  const RodEdges& edges = m_model.rods.edges;
  g.setZero(m_dofs.size());
  add_elastic_gradient(m_model, m_lin, g, m_parallel);
  for (std::size_t k = 0; k < m_model.handles.size(); ++k) {
    const Handle& hd = m_model.handles[k];
    m_handle_force[k].setZero();
    for (int i : hd.particles) m_handle_force[k] += g.segment<3>(DofLayout::x(i));
  }
  Eigen::VectorXd elastic;
  if (scale) {
    elastic = g;
    m_free.project(elastic);
  }
  const double inv_h2 = h > 0 ? 1.0 / (h * h) : 0.0;
  for (int i = 0; i < p.size(); ++i) {
    if (m_free.position[i]) {
      g.segment<3>(DofLayout::x(i)) -= p.force.col(i) + p.mass[i] * m_model.gravity;
      if (inv_h2 > 0)
        g.segment<3>(DofLayout::x(i)) += inv_h2 * p.mass[i] * (p.x.col(i) - m_x_pred.col(i));
    }
    if (m_free.rotation[i] && inv_h2 > 0) {
      const Eigen::Quaterniond D = p.q[i] * m_q_pred[i].conjugate();
      g.segment<3>(DofLayout::theta(i)) +=
          (inv_h2 * m_lin.inertia[i]) * (rotation_difference_jacobian_a(D).transpose() *
                                         rotation_difference(p.q[i], m_q_pred[i]));
    }
  }
  for (int e = 0; e < edges.size(); ++e) {
    if (!m_free.edge[e]) continue;
    const Eigen::Quaterniond D0 = edges.q[e] * edges.q_prev[e].conjugate();
    g.segment<3>(m_dofs.edge(e)) -=
        rotation_difference_jacobian_a(D0).transpose() * edges.torque.col(e);
    if (inv_h2 > 0) {
      const Eigen::Quaterniond D = edges.q[e] * m_edge_pred[e].conjugate();
      g.segment<3>(m_dofs.edge(e)) +=
          (inv_h2 * edges.inertia[e]) * (rotation_difference_jacobian_a(D).transpose() *
                                         rotation_difference(edges.q[e], m_edge_pred[e]));
    }
  }
  // The constrained components of the residual are the supports' reactions.
  m_sliding_force.resize(m_free.sliding.size());
  for (std::size_t k = 0; k < m_free.sliding.size(); ++k)
    m_sliding_force[k] =
        m_free.sliding_normal[k].dot(g.segment<3>(DofLayout::x(m_free.sliding[k])));
  m_free.project(g);
  if (scale) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(m_dofs.size());
    for (int i = 0; i < p.size(); ++i)
      f.segment<3>(DofLayout::x(i)) = p.force.col(i) + p.mass[i] * m_model.gravity;
    m_free.project(f);
    // The rest of g is inertial: g = U' - f + inertia.
    *scale = residual_norm(f) + residual_norm(elastic) + residual_norm(g - elastic + f);
  }
}

void GlobalSolver::hessian_product(double h, const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  const Particles& p = m_model.particles;
  const RodEdges& edges = m_model.rods.edges;
  out.setZero(v.size());
  add_elastic_hessian_product(m_model, m_lin, v, out, m_parallel);
  if (h > 0) {
    const double inv_h2 = 1.0 / (h * h);
    for (int i = 0; i < p.size(); ++i) {
      out.segment<3>(DofLayout::x(i)) += (inv_h2 * p.mass[i]) * v.segment<3>(DofLayout::x(i));
      out.segment<3>(DofLayout::theta(i)) +=
          (inv_h2 * m_lin.inertia[i]) * v.segment<3>(DofLayout::theta(i));
    }
    for (int e = 0; e < edges.size(); ++e)
      out.segment<3>(m_dofs.edge(e)) += (inv_h2 * edges.inertia[e]) * v.segment<3>(m_dofs.edge(e));
  }
  m_free.project(out);
}

double GlobalSolver::residual_norm(const Eigen::VectorXd& g) const {
  // Rotational components (torques, N m) divided by the spacing: force units throughout.
  const double inv_l2 = 1.0 / (m_length_scale * m_length_scale);
  double s = 0;
  for (int i = 0; i < m_dofs.particles; ++i) {
    s += g.segment<3>(DofLayout::x(i)).squaredNorm();
    s += inv_l2 * g.segment<3>(DofLayout::theta(i)).squaredNorm();
  }
  s += inv_l2 * g.tail(3 * m_dofs.edges).squaredNorm();
  return std::sqrt(s);
}

int GlobalSolver::conjugate_gradient(double h, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                                     double rtol) {
  x.setZero(b.size());
  // Workspace kept between calls: at 100 k particles each vector is 5 MB, and fresh ones cost
  // page faults on every iteration. z = M^-1 r and A d share a buffer: A d is dead once r is
  // updated, before z is formed.
  Eigen::VectorXd &r = m_cg_r, &d = m_cg_d, &zAp = m_cg_zAp;
  r = b;
  m_precond.apply(r, zAp, m_free);
  d = zAp;
  double rz = r.dot(d);
  const double target = rtol * residual_norm(b);
  int k = 0;
  while (k < m_settings.max_krylov_iterations) {
    Eigen::VectorXd& Ap = zAp;
    hessian_product(h, d, Ap);
    const double dAd = d.dot(Ap);
    ++k;
    if (!(dAd > 0)) break;  // the Hessian is semidefinite on a null mode: stop on it
    const double alpha = rz / dAd;
    x += alpha * d;
    r -= alpha * Ap;
    if (residual_norm(r) <= target) break;
    Eigen::VectorXd& z = zAp;
    m_precond.apply(r, z, m_free);
    const double rz_new = r.dot(z);
    d = z + (rz_new / rz) * d;
    rz = rz_new;
  }
  return k;
}

void GlobalSolver::add_ground_contacts() {
  // A frictionless ground: particles (spheres) found below n . x = offset + radius are put on it
  // and slide on it for the rest of the step (active set; released at the next step's start).
  const GroundPlane& ground = m_model.ground;
  if (!ground.enabled) return;
  Particles& p = m_model.particles;
  for (int i = 0; i < p.size(); ++i) {
    if (!m_free.position[i]) continue;
    const double gap = ground.normal.dot(p.x.col(i)) - ground.offset - p.radius[i];
    if (gap >= 0) continue;
    if (std::find(m_free.sliding.begin() + static_cast<long>(m_roller_count), m_free.sliding.end(),
                  i) != m_free.sliding.end())
      continue;
    p.x.col(i) -= gap * ground.normal;
    m_free.sliding.push_back(i);
    m_free.sliding_normal.push_back(ground.normal);
  }
}

std::size_t GlobalSolver::memory_bytes() const {
  std::size_t doubles = 0;
  for (const Eigen::VectorXd* v : {&m_g, &m_step, &m_cg_r, &m_cg_d, &m_cg_zAp})
    doubles += static_cast<std::size_t>(v->size());
  doubles += static_cast<std::size_t>(m_x_pred.size() + m_x_saved.size() + m_lin.centroid.size() +
                                      m_lin.inertia.size());
  for (const Eigen::VectorXd& v : m_lin.thread_out) doubles += static_cast<std::size_t>(v.size());
  std::size_t bytes = doubles * sizeof(double);
  bytes += (m_q_pred.size() + m_edge_pred.size() + m_q_saved.size() + m_edge_saved.size() +
            m_rot_saved.size()) *
           sizeof(Eigen::Quaterniond);
  bytes += m_lin.frames.size() * sizeof(GroupLinearisation::Frame);
  bytes += m_free.position.size() * 2 + m_free.edge.size();
  return bytes + m_precond.memory_bytes();
}

Eigen::Vector3d GlobalSolver::reaction(int k) const {
  const Handle& hd = m_model.handles[k];
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  if (hd.kind == Handle::Kind::roller || hd.partial()) {
    // Only the constrained components: a partial displacement load's free axes carry nothing.
    const auto [first, last] = m_free.handle_sliding[static_cast<std::size_t>(k)];
    for (int j = first; j < last; ++j)
      if (j < static_cast<int>(m_sliding_force.size()))
        r += m_sliding_force[j] * m_free.sliding_normal[j];
  } else if (hd.kinematic()) {
    r = m_handle_force[static_cast<std::size_t>(k)];
  }
  return r;
}

StepStats GlobalSolver::solve(double h, double damping_rate) {
  Particles& p = m_model.particles;
  RodEdges& edges = m_model.rods.edges;
  const bool dynamic = h > 0;
  StepStats stats;
  m_free.sliding.resize(m_roller_count);
  m_free.sliding_normal.resize(m_roller_count);

  // The constrained normal components n . (x - X) of the rollers' and partial displacement
  // loads' particles, which the caller has set to their end-of-step values (0 for a roller).
  m_sliding_target.resize(m_roller_count);
  for (std::size_t k = 0; k < m_roller_count; ++k) {
    const int i = m_free.sliding[k];
    m_sliding_target[k] = m_free.sliding_normal[k].dot(p.x.col(i) - p.rest_x.col(i));
  }
  // Prediction x~ = x_n + h v_n (velocities damped by exp(-c h)), the initial guess.
  m_x_pred.resize(3, p.size());
  m_q_pred.resize(p.size());
  m_edge_pred.resize(edges.size());
  const double decay = dynamic ? std::exp(-damping_rate * h) : 1.0;
  for (int i = 0; i < p.size(); ++i) {
    if (dynamic && m_free.position[i]) p.x.col(i) += h * decay * p.v.col(i);
    if (dynamic && m_free.rotation[i]) p.q[i] = exp_rotation(h * decay * p.omega.col(i)) * p.q[i];
    m_x_pred.col(i) = p.x.col(i);
    m_q_pred[i] = p.q[i];
  }
  for (int e = 0; e < edges.size(); ++e) {
    if (dynamic && m_free.edge[e])
      edges.q[e] = exp_rotation(h * decay * edges.omega.col(e)) * edges.q[e];
    m_edge_pred[e] = edges.q[e];
  }
  // The prediction moves them tangentially only: their normal components back to the targets.
  for (std::size_t k = 0; k < m_roller_count; ++k) {
    const int i = m_free.sliding[k];
    const Eigen::Vector3d& n = m_free.sliding_normal[k];
    p.x.col(i) -= n * (n.dot(p.x.col(i) - p.rest_x.col(i)) - m_sliding_target[k]);
  }
  add_ground_contacts();

  linearise_groups(m_model, m_lin, m_parallel);
  Eigen::VectorXd& g = m_g;
  Eigen::VectorXd& d = m_step;
  // The step's force scale: loads, elastic forces and inertial forces at the prediction.
  double scale = 0;
  gradient(h, g, &scale);
  // Below the force that strains a cell by 1e-12 the residual is round-off: a body at rest
  // without loads (scale ~ 0) is converged there rather than iterated to no end. The scale is
  // raised to keep tolerance x scale above that floor.
  const double floor = 1e-12 * m_model.material.elastic.E_L * m_length_scale * m_length_scale *
                       std::sqrt(static_cast<double>(p.size()));
  scale = std::max(scale, floor / m_settings.tolerance);
  double r = residual_norm(g);
  for (;;) {
    stats.relative_residual = r / scale;
    if (r <= m_settings.tolerance * scale) {
      stats.converged = true;
      break;
    }
    if (stats.newton_iterations == m_settings.max_newton_iterations) break;
    if (m_rebuild || h != m_setup_h) {
      m_precond.setup(
          m_model, m_lin, dynamic ? 1.0 / (h * h) : 0.0, m_free,
          [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) { hessian_product(h, v, out); });
      m_rebuild = false;
      m_setup_h = h;
      m_reference_krylov = 0;
      m_solves_since_setup = 0;
      stats.preconditioner_rebuilt = true;
    }
    // Inexact Newton: the linear solve needs only to reach the Newton tolerance (with a margin)
    // if the problem is linear, and less while the residual is far above it.
    const double rtol = std::clamp(0.5 * m_settings.tolerance * scale / r, 1e-12, 0.1);
    const int k = conjugate_gradient(h, -g, d, rtol);
    ++m_solves_since_setup;
    stats.krylov_iterations += k;
    // The reference is the largest of the first solves after a set-up (their counts vary with
    // the residual's content); a later solve far above it means the factor has aged.
    if (m_solves_since_setup < 5)
      m_reference_krylov = std::max({m_reference_krylov, k, 10});
    else if (k > m_settings.rebuild_factor * m_reference_krylov)
      m_rebuild = true;
    ++stats.newton_iterations;

    // Backtracking line search on the objective (Armijo), from the full Newton step.
    const double phi0 = objective(h);
    const double slope = g.dot(d);
    save_state();
    double alpha = 1.0;
    for (int ls = 0; ls < 30; ++ls) {
      apply_increment(m_model, alpha * d);
      linearise_groups(m_model, m_lin, m_parallel);
      const double phi = objective(h);
      if (phi <= phi0 + 1e-4 * alpha * slope + 1e-13 * std::abs(phi0)) break;
      restore_state();
      alpha *= 0.5;
      if (ls == 29) linearise_groups(m_model, m_lin, m_parallel);
    }
    const std::size_t contacts = m_free.sliding.size();
    add_ground_contacts();
    if (m_free.sliding.size() != contacts) linearise_groups(m_model, m_lin, m_parallel);
    gradient(h, g);
    r = residual_norm(g);
  }
  m_solved = true;
  return stats;
}

}  // namespace pbdwood
