#include "fem_reference/newton_iteration.hpp"

#include <deal.II/base/timer.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace fem_reference {

using dealii::PETScWrappers::MPI::Vector;

NewtonIteration::NewtonIteration(NewtonSettings settings, LinearBackend& backend,
                                 const dealii::ConditionalOStream& progress)
    : m_settings(settings), m_backend(backend), m_progress(progress) {}

void NewtonIteration::reinit(const dealii::IndexSet& locally_owned, MPI_Comm comm) {
  m_locally_owned = locally_owned;
  m_comm = comm;
  m_previous_increment.reinit(locally_owned, comm);
  m_residual_scale = 0;
}

void NewtonIteration::move_jump_into_iterate(EquilibriumSystem& system, const double time,
                                             const double load_factor) {
  Vector jump(m_locally_owned, m_comm);
  system.constraints().distribute(jump);
  system.solution() += jump;
  system.update_ghosts();
  system.make_constraints(time, load_factor, false);
}

void NewtonIteration::predict(Vector& du, const Vector& rhs) {
  du = m_previous_increment;
  const double r_norm = m_backend.predictor_residual(du, rhs);
  if (r_norm > rhs.l2_norm()) du = 0;
}

bool NewtonIteration::solve_step(EquilibriumSystem& system, const double time,
                                 const double load_factor, StepRecord& record, RunResult& totals) {
  const bool has_matrix = m_backend.tangent_matrix() != nullptr;
  double reference = 0, relative = 0;
  const Vector start = system.solution();
  const auto fail = [&]() {
    system.solution() = start;
    system.update_ghosts();
    return false;
  };
  Vector du_last(m_locally_owned, m_comm);  // the last increment, if it may be backtracked
  bool may_backtrack = false;
  double previous_norm = 0;
  for (unsigned int it = 0;; ++it) {
    dealii::Timer assembly_timer(m_comm, true);
    system.make_constraints(time, load_factor, it == 0);
    if (it == 0 && !has_matrix) move_jump_into_iterate(system, time, load_factor);
    // The first iteration always needs the tangent; later ones first check the residual.
    system.assemble(time, load_factor, it == 0 && has_matrix);
    double norm = system.residual().l2_norm();
    // Line search (header): u = u_prev + s du, s = 1, 1/2, ...; the iterate ends at the best s.
    if (may_backtrack && std::isfinite(previous_norm) && !(norm < previous_norm)) {
      double s = 1, best_s = 1, best_norm = std::isfinite(norm) ? norm : HUGE_VAL;
      for (unsigned int k = 0; k < m_settings.line_search_halvings && !(norm < previous_norm);
           ++k) {
        system.solution().add(-0.5 * s, du_last);  // from u_prev + s du to u_prev + s/2 du
        s *= 0.5;
        system.update_ghosts();
        system.assemble(time, load_factor, false);
        norm = system.residual().l2_norm();
        if (norm < best_norm) {
          best_norm = norm;
          best_s = s;
        }
      }
      if (best_s != s) {
        system.solution().add(best_s - s, du_last);
        system.update_ghosts();
        system.assemble(time, load_factor, false);
        norm = system.residual().l2_norm();
      }
      ++record.line_searches;
    }
    totals.assembly_s += assembly_timer.wall_time();
    const Vector& rhs = system.residual();
    if (it == 0) reference = norm;
    relative = reference > 0 ? norm / reference : 0.0;
    // A step that adds no load (loads past the end of their ramp) is in equilibrium already:
    // its residual is the previous step's, small against the loads seen so far.
    if (it == 0 && norm <= m_settings.tolerance * m_residual_scale) {
      relative = m_residual_scale > 0 ? norm / m_residual_scale : 0.0;
      break;
    }
    if (it == 0) m_residual_scale = std::max(m_residual_scale, norm);
    // For it = 0 the right-hand side holds the lifted increment of the prescribed DoFs and the
    // unbalanced loads; afterwards it is the free residual alone, since du = 0 is prescribed.
    if (it > 0 && (norm <= m_settings.tolerance * reference || reference == 0)) break;
    const unsigned int max_iterations = system.consistent_tangent()
                                            ? m_settings.max_iterations_consistent
                                            : m_settings.max_iterations;
    if (it >= max_iterations || !std::isfinite(norm) || (it > 0 && norm > 1e6 * reference)) {
      m_progress << "  step at load factor " << load_factor << ": Newton stopped after " << it
                 << " iterations, relative residual " << relative << '\n';
      return fail();
    }
    if (it > 0 && has_matrix) {
      dealii::Timer tangent_timer(m_comm, true);
      system.assemble(time, load_factor, true);
      totals.assembly_s += tangent_timer.wall_time();
    }
    m_backend.update_preconditioner(system.any_damage());
    Vector du(m_locally_owned, m_comm);
    if (it == 0) predict(du, rhs);
    LinearSolveInfo info;
    try {
      info = m_backend.solve(du, rhs);
    } catch (const std::exception& e) {
      m_progress << "  step at load factor " << load_factor << ": linear solve failed: " << e.what()
                 << '\n';
      return fail();
    }
    totals.cg_solve_s += info.solve_s;
    system.constraints().distribute(du);
    system.solution() += du;
    system.update_ghosts();
    // The first increment carries the jump of the prescribed values: it is never scaled.
    may_backtrack = it > 0 && m_settings.line_search_halvings > 0;
    if (may_backtrack) du_last = du;
    previous_norm = norm;
    ++record.newton_iterations;
    record.linear_iterations += info.iterations;
  }
  record.residual = relative;
  m_previous_increment = system.solution();
  m_previous_increment -= start;
  return true;
}

}  // namespace fem_reference
