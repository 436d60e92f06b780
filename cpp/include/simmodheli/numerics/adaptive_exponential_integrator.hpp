#pragma once
// Cox & Matthews' ETDRK4 (J. Comput. Phys. 176, 2002, eq. 26-29) with an embedded error
// estimate and step-size control: Method::AdaptiveEtdrk4, "adaptive_etdrk4".
//
// The split is ETDRK4's (exponential_integrator.hpp): x' = L (x - x_L) + N(t, x) with L the
// Jacobian at a linearization point x_L, integrated exactly through the phi functions of
// h L. The same four remainders N1..N4 (at t, t + h/2, t + h/2, t + h) also give a second-order
// exponential Runge-Kutta solution, weights phi_1 - 2 phi_2 on N1 and phi_2 on N2 and N3
// (the order conditions of Hochbruck & Ostermann, SIAM J. Numer. Anal. 43, 2005: sum b_i =
// phi_1, sum b_i c_i = phi_2); its difference from the fourth-order one is
//   e = h (4 phi_3 - phi_2)(hL) (N1 + N4 - N2 - N3),
// one more matrix-vector product and no evaluation. The step is accepted when the
// weighted max norm max_i |e_i| / (atol_i + rtol max(|x_i|, |x_i'|)) is at most 1, and the
// solution goes on with the fourth-order result (local extrapolation).
//
// Where it fails, the step is doubled instead of retried smaller: the same interval in two
// steps of the next rung (the first sharing N1), accepted when Richardson's estimate of
// their error, (two halves - one step) / (2^4 - 1) (Hairer, Norsett & Wanner, sec. II.4),
// passes the same test. The embedded estimate goes as h^3 while the result's error goes as
// h^5: below the base step it overestimates 20 to 100 times (after the collective jumps of
// sensor noise, measured: docs/integrators.md), where Richardson's is within 0.2..11 of the
// true error. Every step is doubled from then on until the difference shows that the one
// step alone was within kDoublingExit of the tolerance (step_doubling.hpp), where the embedded estimate
// (up to 6 times low at the base step, measured) decides alone again.
//
// While the steps are doubled, the one step is computed only to check them: at the first few
// doubled steps of an episode and then at every 2nd, 4th, ... up to every kMaxCheckInterval-th
// (the interval doubles at each check that stays in doubling mode). The doubled steps between
// two checks are the two halves alone (8 evaluations, not 11), accepted when their embedded
// estimates, scaled by the last check's ratio of Richardson's estimate to them, pass; where
// that fails the check is made on them at once (the one step computed, Richardson decides).
// Only base steps go alone (the scale is their halves', and below the base step the
// controller, which may lengthen the next step, needs Richardson's estimate); the step after
// halves whose estimates say that the one step would now pass (its error within
// kDoublingExit, or its embedded estimate within the tolerance) is a check, so the episode's
// end is found without waiting. The scale
// is an a-posteriori calibration of an asymptotically correct estimate's constant (the
// embedded estimate goes as h^3, the halves' error as h^5: at one rung their ratio is set by
// the solution's derivatives, which vary from sample to sample far less than the inputs;
// Hairer, Norsett & Wanner, sec. II.4, on estimates from two methods of different order).
// Under the Monte Carlo's sensor noise the halves are needed for accuracy at most samples
// (the one step's true error is beyond the tolerance at two thirds of them, and with one step
// a sample the bar rates are 12 % off, measured: docs/integrators.md), so they are what a
// sample costs; the sparse checks bring it from 11.6-11.8 to 8.6-9.0 evaluations on that flight.
//
// Steps on a ladder: each interval between output times is divided, as the fixed-step
// methods do, into the fewest equal steps H no longer than max_step (0: one), and every step
// is a rung h_k = H / 2^k, k = 0..kMaxRung; the controller (h_new = h min(5, max(0.2, 0.9
// err^(-1/3))), Hairer, Norsett & Wanner, Solving ODEs I, sec. II.4) picks the longest rung
// not above h_new that ends on its own grid. So every output ends a step, no right-hand side
// is evaluated beyond it, and the phi functions of each rung are computed once and kept
// until L is taken again (not once a step, as an exponential Rosenbrock method that
// re-linearises at every step would need).
//
// L is taken at the first step, after a reinit() to a new point, where a scheduling
// quantity has moved by more than IntegratorOptions::relinearization_threshold (the
// ETDRK4 rule), and at a rejection where L was not taken (an embedded-estimate failure while
// the steps are not doubled, or a rejected doubled step) when it is the second rejection
// there or at least 50 steps per Jacobian have been accepted so far: far from
// x_L the remainder holds (J - L)(x - x_L), whose fast part the error test sees, so the
// rejections themselves say when L is out of date, and the rate bounds the Jacobians' cost.
// They do not always: under sensor noise through an LQ gain the collective jumps by about
// 1.5 deg at every 20 ms sample, and the coning transient's quadratic terms fail the error
// test even with L taken at that very point (measured). So each new L taken at a rejection
// is judged by its first attempt: if that fails too, the amortized rule's 50 steps per
// Jacobian double (up to 3200), and if it passes they halve back.
//
// A linear part whose phi functions are not finite (a Jacobian with a mode that grows
// beyond e^709 over the step, as the exact derivative of a model at a point where it is
// not Lipschitz: momentum-theory inflow at exactly zero thrust and zero climb speed, the
// helicopter at rest on its skids at flat pitch) is not used: that step is taken with
// L = 0 (the four stages are then the classical RK4's, the embedded estimate still
// applies), L is taken again after the next accepted step, and warnings() says so once.
//
// Failures, as the fixed-step methods' (solver "AETDRK4", ARKODE's numbers): a recoverable
// failure of the right-hand side (RecoverableError, a non-finite derivative or state) is
// a rejected step with half the step, up to kMaxConvergenceFailures in a row
// (AETDRK4_REPTD_RHSFUNC_ERR); kMaxErrorTestFailures rejected doubled steps in a row, or the
// embedded estimate failing at the smallest rung, is AETDRK4_ERR_FAILURE; more than max_steps steps (a
// doubled step is two) between two output times AETDRK4_TOO_MUCH_WORK; any other exception of the right-hand side
// AETDRK4_RHSFUNC_FAIL (nested); a Jacobian that cannot be evaluated AETDRK4_LSETUP_FAIL.
// stats().linear_solver_setups counts the phi-function evaluations. A step allocates only
// when L is taken or a rung's phi functions are first needed.
#include <memory>

#include "simmodheli/numerics/etdrk4_step.hpp"
#include "simmodheli/numerics/step_doubling.hpp"
#include "simmodheli/numerics/integrator.hpp"

namespace simmodheli {

class AdaptiveExponentialIntegrator final : public Integrator {
 public:
  /// The finest rung: H / 2^16.
  static constexpr int kMaxRung = 16;
  /// Rejections in a row (error test) before AETDRK4_ERR_FAILURE (ARKODE's maxnef is 7).
  static constexpr int kMaxErrorTestFailures = 10;
  /// Recoverable right-hand-side failures in a row before AETDRK4_REPTD_RHSFUNC_ERR.
  static constexpr int kMaxConvergenceFailures = 10;
  /// Rejections in a row at one point before L is taken there (or one, with at least 50
  /// accepted steps per Jacobian so far: adaptive_exponential_integrator.cpp).
  static constexpr int kRejectionsBeforeRelinearization = 2;
  /// While the steps are doubled, the one step (Richardson's check) is computed at least
  /// every this many doubled steps (.cpp: from every one, doubling at each check).
  static constexpr int kMaxCheckInterval = StepDoubling::kMaxCheckInterval;

  /// options.method must be AdaptiveEtdrk4 (std::invalid_argument otherwise, or naming a bad
  /// option); rtol and atol (or atol_vector) are the error test's.
  AdaptiveExponentialIntegrator(std::shared_ptr<OdeSystem> system, double t0,
                                const Eigen::Ref<const Eigen::VectorXd>& x0, const IntegratorOptions& options);

  void reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0, double initial_step = 0.0) override;
  /// The first remainder of the next step is evaluated anew (it is anyway after a step).
  void rhs_changed() override { n1_valid_ = false; }
  /// Steps on the ladder to exactly t_out (stop is implied: no evaluation beyond t_out).
  const Eigen::VectorXd& advance_to(double t_out, bool stop = false) override;
  IntegratorStats stats() const override { return stats_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }
  const char* solver_name() const override { return "AETDRK4"; }

  /// The linear part L and its point x_L (empty before the first step).
  const Eigen::MatrixXd& linear_part() const { return lin_.L; }
  const Eigen::VectorXd& linearization_point() const { return lin_.x; }
  /// The rung the next step will try (h = H / 2^rung).
  int rung() const { return rung_; }
  /// The last attempted step's error estimate: its fourth-order result minus the embedded
  /// second-order one, or for a doubled step its two halves' error by Richardson's
  /// (two halves - one step) / 15, or between two checks the larger (in the error norm) of the
  /// halves' embedded estimates times calibration().
  const Eigen::VectorXd& error_estimate() const { return err_; }
  /// Whether the last accepted step was a doubled one (two steps of half its length).
  bool last_step_doubled() const { return last_doubled_; }
  /// Whether the last accepted step was doubled and checked by the one step (Richardson).
  bool last_step_checked() const { return last_checked_; }
  /// The scale of the halves' embedded estimates between two checks (the last check's ratio
  /// of Richardson's estimate to them; 1 before the first).
  double calibration() const { return doubling_.calibration(); }

 private:
  /// The phi functions kept: one step size per slot (the rungs in use).
  static constexpr int kCachedStepSizes = 8;

  void step_toward(double t_final) override;
  IntegratorCapabilities capabilities() const override { return simmodheli::capabilities(Method::AdaptiveEtdrk4); }
  [[noreturn]] void too_much_work(double t_final) override;

  /// Starts the ladder of [t_, t_end]: H and the grid.
  void begin_segment(double t_end);
  /// One accepted step on the current segment (rejected attempts retried inside).
  void accepted_step(const char* function);
  /// One step at rung k into x_next_: true if accepted (t_, x_ moved) by its embedded
  /// estimate; false if that failed (passed_ false) or passed while doubling_.active(). Throws
  /// RecoverableError from the right-hand side.
  bool attempt(int k);
  /// After attempt(k) left its result in x_next_ (or, with halves_ready, after calibrated(k)
  /// left the two halves): the same interval in two steps of rung k + 1, accepted if the
  /// Richardson estimate of their error passes; sets the doubling mode's calibration.
  bool doubled(int k, bool halves_ready);
  /// Between two checks: the two steps of rung k + 1 alone, accepted if their calibrated
  /// embedded estimates pass (false: the halves are left for doubled(k, true)).
  bool calibrated(int k);
  /// The two steps of rung k + 1 from (t_, x_): x_half_ and x_next_, their embedded estimates'
  /// norms into e_first, e_second (the estimates in err_half_, err2_).
  void halves(int k, double& e_first, double& e_second);
  /// One ETDRK4 step from (t, x) with its first remainder n1 into out; RecoverableError if not finite.
  void step_into(double t, double h, const Eigen::VectorXd& x, const Eigen::VectorXd& n1, const Etdrk4Matrices& m,
                 Eigen::VectorXd& out);
  /// The rung of the step the controller chooses after an error e of a step at rung k whose
  /// estimate goes as h^order.
  static int rung_after(int k, double e, double order);
  /// Moves to the end of the accepted step of rung k (x_next_), counting steps steps of h.
  void accept(int k, long steps, double h);
  /// At a rejection (rejections_here counts them at this point): takes L here if the rule
  /// says it is out of date (above), then true.
  bool relinearize_at_rejection(int& rejections_here);
  [[noreturn]] void throw_repeated(const char* function, int k, int failures) const;
  void linearize(double t, const Eigen::VectorXd& x);
  /// f(t, x) into out, counted and checked (the kernel's evaluation).
  auto evaluator() {
    return [this](double t, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
      evaluate_checked(*system_, t, x, out, stats_);
    };
  }
  /// The step's first remainder (kept across rejections); takes L again where a scheduling
  /// quantity moved beyond the threshold.
  void first_remainder();
  /// The step matrices of h; L = 0 at this step if L's are not finite.
  const Etdrk4Matrices& matrices_for(double h);
  /// The longest rung not below k that ends on its own grid from the current position.
  int aligned(int k) const;
  /// The weighted max norm of err for a step from x_start (x_) to x_end.
  double error_norm(const Eigen::VectorXd& err, const Eigen::VectorXd& x_end) const {
    return error_norm(err, x_, x_end);
  }
  double error_norm(const Eigen::VectorXd& err, const Eigen::VectorXd& x_start, const Eigen::VectorXd& x_end) const;
  /// The embedded estimate of the step just taken from the first remainder n1 with the
  /// matrices m (its other remainders in work_).
  void embedded_estimate(const Etdrk4Matrices& m, const Eigen::VectorXd& n1, Eigen::VectorXd& err);
  std::string flag(const char* what) const { return std::string("AETDRK4_") + what; }

  std::shared_ptr<OdeSystem> system_;
  IntegratorStats stats_;
  std::vector<std::string> warnings_;
  double rtol_ = 0.0;
  Eigen::VectorXd atol_;
  double max_step_ = 0.0;      // 0: one base step an interval
  double initial_step_ = 0.0;  // the first step's bound (0: the whole base step)
  double threshold_ = 0.0;     // options.relinearization_threshold

  // The segment [seg_t0_, seg_t1_]: H = base_h_, positions in units of H / 2^kMaxRung.
  double seg_t0_ = 0.0, seg_t1_ = 0.0, base_h_ = 0.0;
  long pos_ = 0, end_pos_ = 0;
  bool in_segment_ = false;
  int rung_ = 0;
  bool rung_from_initial_step_ = true;  // the next segment sets rung_ from initial_step_

  Etdrk4Linear lin_;       // L, x_L, L's scheduling quantities, the phi functions of the rungs (etdrk4_step.hpp)
  bool stale_ = true;      // L is to be taken at the next step
  bool lin_here_ = false;  // L was taken at the current point
  bool unusable_ = false;  // L's phi functions were not finite: L = 0 until the next accepted step
  Eigen::VectorXd s_;      // the step's scheduling quantities
  bool n1_valid_ = false;  // n1_ is N(t_, x_) with the current L and input
  long relinearization_interval_ = 50;  // accepted steps per Jacobian of the amortized rule (.cpp)
  bool probing_ = false;                // the next attempt is the first with an L taken at a rejection
  bool passed_ = false;                 // the last attempt's embedded estimate passed
  bool last_doubled_ = false;           // the last accepted step was doubled
  bool last_checked_ = false;           // the last accepted step was doubled and checked by the one step
  StepDoubling doubling_;               // the step-doubling mode: its checks and calibration

  // The first remainder, the kernel's stages and remainders, the result and the error estimate.
  Eigen::VectorXd n1_, f_, tmp_, x_next_, err_;
  // A doubled step: the one-step result, the first half's end and the second half's first remainder.
  Eigen::VectorXd x_one_, x_half_, n1_half_;
  // After a doubled step failed: its first half (x_half_, its estimate err_half_) is the step of
  // rung half_rung_ from the same point, which the retry takes without computing it again.
  // err2_: the second half's embedded estimate.
  Eigen::VectorXd err_half_, err2_;
  bool half_valid_ = false;
  int half_rung_ = 0;
  Etdrk4Work work_;
  std::string failure_;  // the last recoverable failure's message
};

}  // namespace simmodheli
