#pragma once
// Adaptive load stepping on the load factor lambda in [0, 1]: nominal step 1/load_steps; a failed
// Newton iteration halves the step, down to min_step_fraction of the nominal, below which the run
// stops with the last converged state; an easy step (at most easy_newton_iterations) lets the
// next one double again, up to the nominal, and a hard one (more than hard_newton_iterations)
// halves the next one, so that the step follows what Newton's iteration count says of the
// nonlinearity ahead instead of waiting for a failure.
namespace fem_reference {

class LoadStepControl {
 public:
  LoadStepControl(unsigned int load_steps, double min_step_fraction,
                  unsigned int easy_newton_iterations, unsigned int hard_newton_iterations);
  bool finished() const { return !(m_lambda < 1 - 1e-12); }
  /// The load factor to try next (the step clipped at the end of the path).
  double next();
  double increment() const { return m_dlambda; }  ///< of the step from next()
  double reached() const { return m_lambda; }     ///< last converged load factor
  /// The step from next() converged in `newton_iterations`.
  void accept(unsigned int newton_iterations);
  /// The step from next() failed: halves it; false when it fell below the minimum.
  bool cut_back();

 private:
  double m_nominal, m_min_fraction;
  unsigned int m_easy, m_hard;
  double m_lambda = 0, m_dlambda, m_target = 0;
};

}  // namespace fem_reference
