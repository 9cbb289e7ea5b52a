#include "fem_reference/load_step_control.hpp"

#include <algorithm>

namespace fem_reference {

LoadStepControl::LoadStepControl(const unsigned int load_steps, const double min_step_fraction,
                                 const unsigned int easy_newton_iterations,
                                 const unsigned int hard_newton_iterations,
                                 const double damage_step)
    : m_nominal(1.0 / load_steps),
      m_min_fraction(min_step_fraction),
      m_easy(easy_newton_iterations),
      m_hard(hard_newton_iterations),
      m_damage_step(damage_step),
      m_dlambda(m_nominal) {}

bool LoadStepControl::too_coarse(const double damage_increment) const {
  return m_damage_step > 0 && damage_increment > 2 * m_damage_step &&
         !(0.5 * m_dlambda < m_min_fraction * m_nominal);
}

double LoadStepControl::next() {
  m_dlambda = std::min(m_dlambda, 1 - m_lambda);
  m_target = m_lambda + m_dlambda;
  return m_target;
}

void LoadStepControl::accept(const unsigned int newton_iterations, const double damage_increment) {
  m_lambda = m_target;
  const double q = m_damage_step > 0 ? damage_increment / m_damage_step : 0.0;
  if (newton_iterations <= m_easy && q <= 0.5)
    m_dlambda = std::min(2 * m_dlambda, m_nominal);
  else if (newton_iterations > m_hard)
    m_dlambda = std::max(0.5 * m_dlambda, m_min_fraction * m_nominal);
  if (q > 1) m_dlambda = std::max(m_dlambda * std::max(0.25, 1 / q), m_min_fraction * m_nominal);
}

bool LoadStepControl::cut_back() {
  m_dlambda *= 0.5;
  return !(m_dlambda < m_min_fraction * m_nominal);
}

}  // namespace fem_reference
