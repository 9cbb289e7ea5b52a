#include "pbdwood/solver/solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/ground.hpp"
#include "pbdwood/constraints/kernel_dispatch.hpp"
#include "pbdwood/constraints/rod_direct_solver.hpp"
#include "pbdwood/constraints/shape_matching.hpp"
#include "pbdwood/global/elastic_terms.hpp"
#include "pbdwood/model/quaternion.hpp"
#include "pbdwood/model/topology.hpp"
#include "pbdwood/solver/colour_sweep.hpp"

namespace pbdwood {

Solver::Solver(Model& model, Numerics numerics)
    : m_model(model),
      m_numerics(std::move(numerics)),
      m_parallel(model.particles.size() >= kParallelThreshold),
      m_rod_batches(plan_rod_direct_batches(model.rods)) {
  m_handle_constraints.reserve(m_model.handles.size());
  for (const Handle& hd : m_model.handles)
    m_handle_constraints.push_back(hd.kinematic() ? handle_constraints(m_model, hd)
                                                  : HandleConstraints{});
  m_edge_boost.resize(m_model.rods.edges.size());
  m_handle_impulse.assign(m_model.handles.size(), Eigen::Vector3d::Zero());
  for (const Handle& hd : m_model.handles)
    m_has_rollers |= hd.kind == Handle::Kind::roller || hd.partial();
  m_group_lanes = wide_kernels_supported() ? kWideGroupBatch : kGroupBatch;
  // update_velocities() reads the reactions of the kinematic displacement handles every substep
  // (a partial one's reaction is its projection impulse).
  m_read_every_substep.assign(m_model.groups.size(), 0);
  for (std::size_t k = 0; k < m_model.handles.size(); ++k)
    if (m_model.handles[k].kind == Handle::Kind::displacement && m_model.handles[k].kinematic())
      for (int g : m_handle_constraints[k].groups) m_read_every_substep[g] = 1;
  if (m_numerics.global()) {
    GlobalSettings settings;
    settings.tolerance = m_numerics.tolerance;
    // The global solver has no multipliers: the Gauss-Seidel ones (about 0.9 KB per particle)
    // are released; constraint_forces() refuses such a model.
    m_model.groups.lambda = {};
    m_model.rods.lambda_ss.resize(3, 0);
    m_model.rods.lambda_bt.resize(3, 0);
    m_model.rods.lambda_c.resize(3, 0);
    m_global = std::make_unique<GlobalSolver>(m_model, settings,
                                              m_model.particles.size() >= kGlobalParallelThreshold);
  }
  const Energies e = energies();
  m_energy_bound = e.kinetic + e.elastic;
}

void Solver::step() {
  const double h = m_numerics.substep_s();
  if (m_global) {
    m_convergence.newton_iterations.push_back(0);
    m_convergence.krylov_iterations.push_back(0);
    m_convergence.relative_residual.push_back(0);
  }
  if (m_global && m_numerics.mode == Numerics::Mode::statics) {
    m_time = (m_frame + 1) * m_numerics.dt_s;
    advance_global(0);
  } else {
    for (int s = 0; s < m_numerics.substeps; ++s) {
      if (m_global)
        advance_global(h);
      else
        advance(h, s + 1 == m_numerics.substeps);
    }
  }
  ++m_frame;
  check_state();
}

void Solver::resolve_load_step() {
  if (!(m_global && m_numerics.mode == Numerics::Mode::statics))
    throw std::logic_error("resolve_load_step needs the global solver's static mode");
  advance_global(0);
  check_state();
}

void Solver::substep(double h) {
  if (m_global)
    advance_global(h);
  else
    advance(h, true);
}

void Solver::drive_handles(double t) {
  Particles& p = m_model.particles;
  for (const Handle& hd : m_model.handles) {
    if (hd.kind != Handle::Kind::displacement) continue;
    const Eigen::Vector3d u = hd.ramp_factor(t) * hd.value;
    if (!hd.partial()) {
      for (int i : hd.particles) p.x.col(i) = p.rest_x.col(i) + u;
      continue;
    }
    // Only the prescribed components; a particle kinematic through another handle keeps its
    // motion.
    for (int i : hd.particles) {
      if (p.inv_mass[i] == 0) continue;
      for (int c = 0; c < 3; ++c)
        if (hd.prescribes(c)) p.x(c, i) = p.rest_x(c, i) + u[c];
    }
  }
}

void Solver::advance_global(double h) {
  Particles& p = m_model.particles;
  const bool statics = h <= 0;
  const double t_end = statics ? m_time : m_time + h;
  if (statics && m_static_force.cols() != p.size()) m_static_force.setZero(3, p.size());
  apply_handles(t_end);
  // The step starts from x_prev (velocities and work are taken from it); kinematic particles
  // then move to their end-of-step positions before the solve.
  p.x_prev = p.x;
  p.q_prev = p.q;
  m_model.rods.edges.q_prev = m_model.rods.edges.q;
  drive_handles(t_end);
  record(m_global->solve(statics ? 0.0 : h, m_numerics.damping_per_s));
  if (!statics) {
    update_velocities(h);
    m_time = t_end;
    ++m_substep;
    return;
  }
  // A load step: the body is at rest; the loads' work is integrated by the trapezoid rule over
  // the step's displacement (exact for loads proportional to the time's ramp in a linear body).
  double work = 0;
  for (int i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d dx = p.x.col(i) - p.x_prev.col(i);
    if (p.inv_mass[i] > 0)
      work +=
          (0.5 * (p.force.col(i) + m_static_force.col(i)) + p.mass[i] * m_model.gravity).dot(dx);
  }
  for (int k = 0; k < static_cast<int>(m_model.handles.size()); ++k) {
    const Handle& hd = m_model.handles[k];
    if (hd.kind != Handle::Kind::displacement) continue;
    Eigen::Vector3d du = Eigen::Vector3d::Zero();
    for (int i : hd.particles) du += p.x.col(i) - p.x_prev.col(i);
    work += handle_state(k).reaction.dot(du / static_cast<double>(hd.particles.size()));
  }
  m_external_work += work;
  m_static_force = p.force;
  p.v.setZero();
  p.omega.setZero();
  m_model.rods.edges.omega.setZero();
  ++m_substep;
}

void Solver::record(const StepStats& s) {
  ConvergenceLog& c = m_convergence;
  if (c.newton_iterations.empty()) {  // a substep called on its own, outside step()
    c.newton_iterations.push_back(0);
    c.krylov_iterations.push_back(0);
    c.relative_residual.push_back(0);
  }
  c.newton_iterations.back() += s.newton_iterations;
  c.krylov_iterations.back() += s.krylov_iterations;
  c.relative_residual.back() = std::max(c.relative_residual.back(), s.relative_residual);
  c.worst_newton = std::max(c.worst_newton, s.newton_iterations);
  c.worst_krylov = std::max(c.worst_krylov, s.krylov_iterations);
  c.worst_residual = std::max(c.worst_residual, s.relative_residual);
  ++c.steps;
  if (!s.converged) ++c.unconverged_steps;
  if (s.preconditioner_rebuilt) ++c.preconditioner_setups;
}

void Solver::advance(double h, bool keep_multipliers) {
  const double t_end = m_time + h;
  apply_handles(t_end);
  predict(h);
  project(h, keep_multipliers);
  update_velocities(h);
  m_time = t_end;
  ++m_substep;
}

void Solver::apply_handles(double t_end) {
  Particles& p = m_model.particles;
  p.force.setZero();
  for (const Handle& hd : m_model.handles) {
    const double f = hd.ramp_factor(t_end);
    if (hd.kind == Handle::Kind::force) {
      const Eigen::Vector3d per_particle = f * hd.value / static_cast<double>(hd.particles.size());
      for (int i : hd.particles) p.force.col(i) += per_particle;
    }
  }
}

void Solver::predict(double h) {
  Particles& p = m_model.particles;
  RodEdges& edges = m_model.rods.edges;
  const double decay = std::exp(-m_numerics.damping_per_s * h);
  const double t_end = m_time + h;
  const int n = p.size();
  // Work of the external loads over this substep is accumulated after the projection, from the
  // actual displacement; remember where the substep starts.
#pragma omp parallel for schedule(static) if (m_parallel)
  for (int i = 0; i < n; ++i) {
    p.x_prev.col(i) = p.x.col(i);
    p.q_prev[i] = p.q[i];
    if (p.inv_mass[i] > 0) {
      p.v.col(i) += h * (m_model.gravity + p.inv_mass[i] * p.force.col(i));
      p.v.col(i) *= decay;
      p.x.col(i) += h * p.v.col(i);
    }
    if (p.inv_inertia[i] > 0) {
      // Spheres have isotropic inertia, so there is no gyroscopic term to integrate.
      p.omega.col(i) *= decay;
      rotate_by(p.q[i], h * p.omega.col(i));
    }
  }
  // Kinematic driven particles move to their end-of-substep positions; a partial displacement
  // load's particles are predicted like any other and projected after every sweep
  // (project_rollers).
  for (const Handle& hd : m_model.handles) {
    if (hd.kind != Handle::Kind::displacement || hd.partial()) continue;
    const Eigen::Vector3d u = hd.ramp_factor(t_end) * hd.value;
    for (int i : hd.particles) p.x.col(i) = p.rest_x.col(i) + u;
  }
  const int ne = edges.size();
#pragma omp parallel for schedule(static) if (m_parallel)
  for (int e = 0; e < ne; ++e) {
    edges.q_prev[e] = edges.q[e];
    if (!edges.fixed[e]) {
      edges.omega.col(e) += (h / edges.inertia[e]) * edges.torque.col(e);
      edges.omega.col(e) *= decay;
      rotate_by(edges.q[e], h * edges.omega.col(e));
    }
  }
}

namespace {
/// Rod and coupling constraints per call of the range kernels: 16 batches, small enough to split
/// a colour evenly over the threads, large enough to amortise a call.
constexpr int kRodChunk = 16 * kRodBatch;
}  // namespace

void Solver::stabilise_edges() {
  // Geometric stiffness (Andrews, Teichmann and Kry 2017, "Geometric stiffness for real-time
  // constrained multibody dynamics", diagonal form): a constraint carrying the multiplier lambda
  // has, with respect to the rotation of the frame it acts on, the stiffness
  // lambda d^2C/dtheta^2 / h^2, which the linearised solve leaves out. At large substeps the light
  // rod frames then overshoot and gain energy (seen here at h >= 0.1 ms with the direct rod
  // solve). The stable fix adds h^2 |K_g| to the frame's inertia in the solve: |lambda| for
  // stretch-shear (|d^2C/dtheta^2| ~ |u| = 1) and |lambda| / 4 per end for bend-twist
  // (C ~ dtheta / 2), from the current multipliers: the previous substep's in the first
  // iteration, this substep's from the second on (project()). It scales as h^2 and vanishes as
  // h -> 0.
  //
  // Called inside the projection's parallel region: every edge appears at most once in a colour
  // of either array, so each colour's sums are conflict-free, and colour after colour they are
  // taken in the array order, as one thread would take them.
  RodSet& rods = m_model.rods;
  RodEdges& edges = rods.edges;
  Eigen::VectorXd& boost = m_edge_boost;  // sized by the constructor
  const int ne = edges.size();
#pragma omp for schedule(static)
  for (int e = 0; e < ne; ++e) boost[e] = 0.0;
  sweep_colours(rods.ss_colours, kRodChunk, [&](int first, int last) {
    for (int k = first; k < last; ++k)
      boost[rods.stretch_shear[k].edge] += rods.lambda_ss.col(k).norm();
  });
  sweep_colours(rods.bt_colours, kRodChunk, [&](int first, int last) {
    for (int k = first; k < last; ++k) {
      const double b = 0.25 * rods.lambda_bt.col(k).norm();
      boost[rods.bend_twist[k].e0] += b;
      boost[rods.bend_twist[k].e1] += b;
    }
  });
#pragma omp for schedule(static)
  for (int e = 0; e < ne; ++e)
    edges.inv_inertia[e] = edges.fixed[e] ? 0.0 : 1.0 / (edges.inertia[e] + boost[e]);
}

void Solver::project(double h, bool keep_multipliers) {
  Particles& p = m_model.particles;
  RodSet& rods = m_model.rods;
  ShapeMatchingGroups& groups = m_model.groups;
  // Every multiplier starts the substep at zero: the kernels take them as zero in the first
  // iteration and overwrite them (stabilise_edges at the start of the first has read the previous
  // substep's), so no zeroing pass runs over them (10 MB of rod and 87 MB of group multipliers at
  // 100 k particles). The group multipliers of the last iteration are read only by the reactions
  // and forces: those of the displacement handles' groups every substep (update_velocities), all of
  // them after a step (handle_state, constraint_forces); a substep inside a step writes only the
  // former. The rods' are all read by the next substep's stabilise_edges.
  const int rot_it = m_numerics.rotation_iterations;
  const bool direct_rods = m_numerics.rod_solver == Numerics::RodSolver::direct;
  const GroundPlane ground = m_model.ground;

#pragma omp parallel if (m_parallel)
  for (int it = 0; it < m_numerics.iterations; ++it) {
    // From the second iteration on, the geometric stiffness is taken from this substep's own
    // multipliers: under a sudden load the previous substep's are far too small (zero in the
    // first substep), and 2-4 iterations at 0.5 ms substeps then blew up in the first frame of the
    // example beam (docs/gauss-seidel.md).
    stabilise_edges();
    // Rods first: they carry the stiffest (longitudinal) part.
    if (direct_rods) {
      // Batches of kRodDirectBatch rods (one per SIMD lane), then any rod that does not fit the
      // batched layout; rods share no degree of freedom, so the order and schedule do not
      // change the result. Static, in contiguous halves: neighbouring batches are neighbouring
      // rods whose particles share cache lines, and handing them out in turn (dynamic, 1) makes
      // the two threads write the same lines all along the rods (BM_RodSegmentsDirectBatched). A
      // plan with rods of very unequal length will want its batches balanced by cost here.
      const int batches = static_cast<int>(m_rod_batches.batches.size());
#pragma omp for schedule(static)
      for (int t = 0; t < m_rod_batches.tasks(); ++t) {
        if (t < batches)
          solve_rods_direct_batch(rods, m_rod_batches.batches[t], p, h, it == 0);
        else
          solve_rod_direct(rods, m_rod_batches.scalar_rods[t - batches], p, h, it == 0);
      }
    } else {
      // Constraints of one colour in batches of kRodBatch, one per SIMD lane, kRodChunk
      // constraints per call.
      sweep_colours(rods.ss_colours, kRodChunk, [&](int first, int last) {
        project_stretch_shear_range(rods, p, first, last, h, it == 0);
      });
      sweep_colours(rods.bt_colours, kRodChunk, [&](int first, int last) {
        project_bend_twist_range(rods, first, last, h, it == 0);
      });
    }  // Gauss-Seidel rods
    sweep_colours(rods.c_colours, kRodChunk, [&](int first, int last) {
      project_orientation_coupling_range(rods, p, first, last, h, it == 0);
    });
    // Groups of one colour in batches of m_group_lanes, one per SIMD lane.
    const bool last_iteration = it + 1 == m_numerics.iterations;
    const MultiplierUse use{
        it == 0, last_iteration && !keep_multipliers ? m_read_every_substep.data() : nullptr};
    sweep_colours(groups.colour_offsets, m_group_lanes, [&](int first, int last) {
      project_shape_matching_batch(groups, first, last - first, p, h, rot_it, use, m_group_lanes);
    });
    if (ground.enabled) {
#pragma omp for schedule(static)
      for (int i = 0; i < p.size(); ++i)
        if (p.inv_mass[i] > 0)
          project_ground(p.x.col(i), p.radius[i], ground.normal, ground.offset);
    }
    if (m_has_rollers) {
#pragma omp single
      project_rollers(it == 0, m_time + h);
    }
  }
}

void Solver::project_rollers(bool first_iteration, double t_end) {
  // The roller's hard constraint C_i = n . (x_i - X_i) = 0 per free particle, projected like a
  // collision (Müller et al. 2007, sec. 3.3): with w_i = 1 / m_i and |grad C| = 1, XPBD's
  // dlambda = -C / w = -m C and dx = -n C (Macklin et al. 2016, eq. 18 at zero compliance). The
  // multipliers of the substep sum to the roller's force on the body, lambda n / h^2
  // (handle_state). A partial displacement load imposes C_ic = x_ic - X_ic - u_c(t_end) = 0 for
  // each prescribed axis c in the same way, so its force has the prescribed components alone.
  // Kinematic particles (also in a clamp or a driven load) keep their motion.
  Particles& p = m_model.particles;
  for (std::size_t k = 0; k < m_model.handles.size(); ++k) {
    const Handle& hd = m_model.handles[k];
    Eigen::Vector3d impulse = first_iteration ? Eigen::Vector3d::Zero() : m_handle_impulse[k];
    if (hd.kind == Handle::Kind::roller) {
      double lambda = 0;
      for (int i : hd.particles) {
        if (p.inv_mass[i] == 0) continue;
        const double C = hd.normal.dot(p.x.col(i) - p.rest_x.col(i));
        p.x.col(i) -= C * hd.normal;
        lambda -= p.mass[i] * C;
      }
      impulse += lambda * hd.normal;
    } else if (hd.partial()) {
      const Eigen::Vector3d u = hd.ramp_factor(t_end) * hd.value;
      for (int i : hd.particles) {
        if (p.inv_mass[i] == 0) continue;
        for (int c = 0; c < 3; ++c) {
          if (!hd.prescribes(c)) continue;
          const double C = p.x(c, i) - p.rest_x(c, i) - u[c];
          p.x(c, i) -= C;
          impulse[c] -= p.mass[i] * C;
        }
      }
    } else {
      continue;
    }
    m_handle_impulse[k] = impulse;
  }
}

void Solver::update_velocities(double h) {
  Particles& p = m_model.particles;
  RodEdges& edges = m_model.rods.edges;
  const int n = p.size();
  double work = 0;
#pragma omp parallel for schedule(static) reduction(+ : work) if (m_parallel)
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dx = p.x.col(i) - p.x_prev.col(i);
    p.v.col(i) = dx / h;
    p.omega.col(i) = rotation_difference(p.q[i], p.q_prev[i]) / h;
    if (p.inv_mass[i] > 0) work += (p.force.col(i) + p.mass[i] * m_model.gravity).dot(dx);
  }
  // Driven handles do work through their reactions.
  for (int k = 0; k < static_cast<int>(m_model.handles.size()); ++k) {
    const Handle& hd = m_model.handles[k];
    if (hd.kind != Handle::Kind::displacement) continue;
    const Eigen::Vector3d r = handle_state(k).reaction;
    Eigen::Vector3d du = Eigen::Vector3d::Zero();
    for (int i : hd.particles) du += p.x.col(i) - p.x_prev.col(i);
    work += r.dot(du / static_cast<double>(hd.particles.size()));
  }
  m_external_work += work;
  const int ne = edges.size();
  double torque_work = 0;
#pragma omp parallel for schedule(static) reduction(+ : torque_work) if (m_parallel)
  for (int e = 0; e < ne; ++e) {
    const Eigen::Vector3d dtheta = rotation_difference(edges.q[e], edges.q_prev[e]);
    edges.omega.col(e) = dtheta / h;
    torque_work += edges.torque.col(e).dot(dtheta);
  }
  m_external_work += torque_work;
}

void Solver::check_state() const {
  const Particles& p = m_model.particles;
  const long step = m_frame;
  for (int i = 0; i < p.size(); ++i) {
    if (!p.x.col(i).allFinite() || !p.v.col(i).allFinite() || !p.q[i].coeffs().allFinite()) {
      std::ostringstream msg;
      msg << "numerical blow-up at step " << step << " (t = " << m_time << " s): particle " << i
          << " at rest position (" << p.rest_x.col(i).transpose() << ") has a non-finite state";
      throw BlowUpError(msg.str());
    }
  }
  // Energy enters only through the loads and the initial state, so kinetic energy far above
  // that is an instability (PBD's failure mode at too large steps, PositionBasedDynamics PR #11).
  // The elastic energy is not bounded this way: an unconverged XPBD iterate leaves residuals
  // whose energy at the physical compliance exceeds the work done, without being unstable; so
  // it is not computed here (a pass over every constraint, once per frame, for nothing).
  const double total = kinetic_energy();
  const double bound = 2.0 * (m_energy_bound + std::max(0.0, m_external_work)) + 1e-9;
  if (total > bound) {
    int worst = 0;
    double vmax = -1;
    for (int i = 0; i < p.size(); ++i)
      if (p.v.col(i).norm() > vmax) vmax = p.v.col(i).norm(), worst = i;
    std::ostringstream msg;
    msg << "numerical blow-up at step " << step << " (t = " << m_time << " s): kinetic energy "
        << total << " J exceeds twice the energy put in (" << 0.5 * (bound - 1e-9)
        << " J); fastest particle " << worst << " at rest position ("
        << p.rest_x.col(worst).transpose() << "), |v| = " << vmax << " m/s";
    throw BlowUpError(msg.str());
  }
}

double Solver::kinetic_energy() const {
  const Particles& p = m_model.particles;
  const RodEdges& edges = m_model.rods.edges;
  double kin = 0;
  const int n = p.size();
#pragma omp parallel for reduction(+ : kin) if (m_parallel)
  for (int i = 0; i < n; ++i) {
    if (p.inv_mass[i] > 0) kin += 0.5 * p.mass[i] * p.v.col(i).squaredNorm();
    if (p.inv_inertia[i] > 0) kin += 0.5 / p.inv_inertia[i] * p.omega.col(i).squaredNorm();
  }
  for (int k = 0; k < edges.size(); ++k)
    if (!edges.fixed[k]) kin += 0.5 * edges.inertia[k] * edges.omega.col(k).squaredNorm();
  return kin;
}

bool Solver::remove_group_member(int g, int i) {
  return pbdwood::remove_group_member(m_model, g, i);
}

bool Solver::cut_rod_edge(int e) {
  if (!m_global)
    throw std::logic_error(
        "cutting rod edges needs the global solver (pbd.solver = \"global\"): the Gauss-Seidel "
        "rod kernels project every rod constraint");
  if (!pbdwood::cut_rod_edge(m_model, e)) return false;
  m_global->freeze_edge(e);
  return true;
}

Energies Solver::energies() const {
  const Particles& p = m_model.particles;
  const RodSet& rods = m_model.rods;
  const ShapeMatchingGroups& groups = m_model.groups;
  Energies e;
  e.kinetic = kinetic_energy();
  e.external_work = m_external_work;
  if (m_global && m_global->solved()) {
    // The global solver leaves every group at the polar rotation of the state it returned.
    e.elastic = elastic_energy(m_model, m_parallel);
    return e;
  }
  double el = 0;
  for (const auto& s : rods.stretch_shear)
    if (rods.active(s))
      el += stretch_shear_energy(p.x.col(s.p0), p.x.col(s.p1), rods.edges.q[s.edge], s.rest_length,
                                 s.compliance);
  for (const auto& b : rods.bend_twist)
    if (rods.active(b))
      el += bend_twist_energy(rods.edges.q[b.e0], rods.edges.q[b.e1], b.rest_darboux, b.compliance);
  for (const auto& c : rods.coupling)
    if (rods.active(c))
      el += orientation_coupling_energy(p.q[c.particle], rods.edges.q[c.edge], c.rest_relative,
                                        c.compliance);
  const int ng = groups.size();
#pragma omp parallel for reduction(+ : el) if (m_parallel)
  for (int g = 0; g < ng; ++g) el += shape_matching_energy(groups, g, p);
  e.elastic = el;
  return e;
}

HandleState Solver::handle_state(int k) const {
  const Handle& hd = m_model.handles[k];
  const Particles& p = m_model.particles;
  HandleState s;
  for (int i : hd.particles) s.displacement += p.x.col(i) - p.rest_x.col(i);
  s.displacement /= static_cast<double>(hd.particles.size());
  if (hd.kind == Handle::Kind::force) {
    s.reaction = hd.ramp_factor(m_time) * hd.value;
  } else if (m_global) {
    s.reaction = m_global->reaction(k);
  } else if (hd.kind == Handle::Kind::roller || hd.partial()) {
    const double h = m_numerics.substep_s();
    s.reaction = m_handle_impulse[k] / (h * h);
  } else {
    s.reaction = -constraint_force_sum(m_model, m_numerics.substep_s(), m_handle_constraints[k]);
  }
  return s;
}

bool Solver::at_rest() const {
  const Energies e = energies();
  return e.kinetic <= m_numerics.rest_tolerance * e.elastic + 1e-30;
}

}  // namespace pbdwood
