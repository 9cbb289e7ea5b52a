#pragma once
// Adaptive load stepping on the load factor lambda in [0, 1]: nominal step 1/load_steps; a failed
// Newton iteration halves the step, down to min_step_fraction of the nominal, below which the run
// stops with the last converged state; an easy step (at most easy_newton_iterations) lets the
// next one double again, up to the nominal, and a hard one (more than hard_newton_iterations)
// halves the next one, so that the step follows what Newton's iteration count says of the
// nonlinearity ahead instead of waiting for a failure. With a damage step target (IMPL-EX,
// ProblemSettings::implex_damage_step) the step also follows the largest damage increment of any
// point: a converged step above twice the target is rejected and halved (while it can be), and
// the next step is scaled by target / increment (at most by 1/4) when the increment exceeds the
// target, and may grow only when it was below half of it.
namespace fem_reference {

class LoadStepControl {
 public:
  LoadStepControl(unsigned int load_steps, double min_step_fraction,
                  unsigned int easy_newton_iterations, unsigned int hard_newton_iterations,
                  double damage_step = 0);
  bool finished() const { return !(m_lambda < 1 - 1e-12); }
  /// The load factor to try next (the step clipped at the end of the path).
  double next();
  double increment() const { return m_dlambda; }  ///< of the step from next()
  double reached() const { return m_lambda; }     ///< last converged load factor
  /// The step from next() converged with this largest damage increment of a point: too coarse to
  /// keep (twice the damage step target, and the step can still be halved).
  bool too_coarse(double damage_increment) const;
  /// The step from next() converged in `newton_iterations`, with the largest damage increment of
  /// a point `damage_increment`.
  void accept(unsigned int newton_iterations, double damage_increment = 0);
  /// The step from next() failed: halves it; false when it fell below the minimum.
  bool cut_back();

 private:
  double m_nominal, m_min_fraction;
  unsigned int m_easy, m_hard;
  double m_damage_step;  ///< 0 = no damage control
  double m_lambda = 0, m_dlambda, m_target = 0;
};

}  // namespace fem_reference
