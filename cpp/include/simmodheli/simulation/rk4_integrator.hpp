#pragma once
// The classical fourth-order Runge-Kutta method with fixed steps (Kutta 1901; Hairer,
// Norsett & Wanner, Solving Ordinary Differential Equations I, sec. II.1): no error
// estimate and no step-size control, so its cost is known in advance and does not depend
// on what excites the model (gusts, sensor noise, command steps). Between the current
// time and each output time it takes the fewest equal steps no longer than
// IntegratorOptions::max_step, so every output (every sample of a zero-order hold) is a
// step's end: a held input that changes there never falls inside a step, and no
// right-hand side is evaluated beyond it. Its stability interval on the imaginary axis is
// 2*sqrt(2) = 2.83: the step must stay below 2.83 / |lambda| of the fastest lightly damped
// mode (the 51 Hz rotor and bar modes; the "fast" accuracy preset sets it from the rotor
// speed, docs/integrators.md). A recoverable failure of the right-hand side
// (RecoverableError, a non-finite derivative) is retried from the start of the interval
// with twice as many steps, up to four times.
#include <memory>
#include <string>
#include <vector>

#include "simmodheli/simulation/integrator.hpp"
#include "simmodheli/simulation/rk4_step.hpp"

namespace simmodheli {

class Rk4Integrator final : public Integrator {
 public:
  /// options.method must be Rk4 and options.max_step > 0 (std::invalid_argument otherwise);
  /// the tolerances are not used.
  Rk4Integrator(std::shared_ptr<OdeSystem> system, double t0, const Eigen::Ref<const Eigen::VectorXd>& x0,
                const IntegratorOptions& options);

  /// The method carries no history: a restart only moves the point (initial_step unused).
  void reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, double initial_step = 0.0) override;
  /// Nothing to do: every step starts with a fresh evaluation of f.
  void rhs_changed() override {}
  /// Equal steps no longer than max_step from the current time to exactly t_out (stop is
  /// implied: no evaluation beyond t_out).
  const Eigen::VectorXd& advance_to(double t_out, bool stop = false) override;
  IntegratorStats stats() const override { return stats_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }
  const char* solver_name() const override { return "RK4"; }

  /// The largest step (IntegratorOptions::max_step).
  double max_step() const { return max_step_; }

 private:
  void step_toward(double t_final) override;
  void clear_stop_time() override {}
  [[noreturn]] void too_much_work(double t_final) override;
  /// n equal steps from (t_, x_) to t_out, retried with twice the steps after a
  /// recoverable failure; SolverError (named for `function`) when the retries fail.
  void interval(const char* function, double t_out, long n);
  /// n equal steps from (t_, x_) to t_out; false (t_, x_ restored) on a recoverable failure.
  bool try_interval(double t_out, long n);
  /// One step of size h from (t, x) into x_next; false on a recoverable failure.
  bool step(double t, double h, const Eigen::VectorXd& x, Eigen::VectorXd& x_next);
  void evaluate(double t, const Eigen::VectorXd& x, Eigen::VectorXd& k);
  /// The number of equal steps of at most max_step over [t_, t_out].
  long steps_for(double t_out) const;

  std::shared_ptr<OdeSystem> system_;
  double max_step_ = 0.0;
  Rk4Work work_;
  Eigen::VectorXd x_next_, x_start_;
  IntegratorStats stats_;
  std::vector<std::string> warnings_;
  std::string failure_;  // the last recoverable failure's message
  double failure_t_ = 0.0;
};

}  // namespace simmodheli
