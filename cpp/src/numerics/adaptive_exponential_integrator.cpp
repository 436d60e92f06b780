#include "simmodheli/numerics/adaptive_exponential_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "simmodheli/errors.hpp"
#include "simmodheli/numerics/linear_part.hpp"

namespace simmodheli {

namespace {
// The return codes of the SolverErrors, ARKODE's numbers for the same failures.
constexpr int kTooMuchWork = -1;
constexpr int kErrFailure = -3;
constexpr int kRhsFailed = -8;
constexpr int kRepeatedRecoverable = -10;
// The step-size controller's safety factor and bounds (Hairer, Norsett & Wanner, sec. II.4);
// the error estimate is of the second-order solution, so err ~ h^3.
constexpr double kSafety = 0.9;
constexpr double kMinFactor = 0.2;
constexpr double kMaxFactor = 5.0;
// A rejection where L was not taken takes it again when at least this many steps were
// accepted per Jacobian so far: a Jacobian and the phi functions of the rungs in use cost
// about as much as that many steps, so a stale L is replaced at most at that rate.
constexpr long kStepsPerRejectionRelinearization = 50;
// The amortized rule's interval doubles (up to this) after each new L that fails the step
// the old one failed, and halves back after each that passes it.
constexpr long kMaxStepsPerRejectionRelinearization = 50L << 6;
// The step-doubling mode's constants (numerics/step_doubling.hpp).
constexpr double kRichardsonDivisor = StepDoubling::kRichardsonDivisor;
constexpr long kUnits = 1L << AdaptiveExponentialIntegrator::kMaxRung;  // grid points a base step
long rung_units(int k) { return 1L << (AdaptiveExponentialIntegrator::kMaxRung - k); }
}  // namespace

AdaptiveExponentialIntegrator::AdaptiveExponentialIntegrator(std::shared_ptr<OdeSystem> system, double t0,
                                                             const Eigen::Ref<const Eigen::VectorXd>& x0,
                                                             const IntegratorOptions& options)
    : Integrator(t0, x0, options.max_steps), system_(std::move(system)) {
  check_construction("AdaptiveExponentialIntegrator", system_.get(), t0, x0, options, Method::AdaptiveEtdrk4);
  const int n = system_->size();
  rtol_ = options.rtol;
  atol_ = options.atol_vector.size() ? options.atol_vector : Eigen::VectorXd::Constant(n, options.atol);
  max_step_ = options.max_step;
  initial_step_ = options.initial_step;
  threshold_ = options.relinearization_threshold;
  if (threshold_ > 0.0) s_.resize(system_->n_scheduling());
  lin_.s.resize(s_.size());
  lin_.cache.resize(kCachedStepSizes);
  for (Eigen::VectorXd* v : {&n1_, &f_, &tmp_, &x_next_, &err_, &x_one_, &x_half_, &n1_half_, &err_half_, &err2_})
    v->resize(n);
  work_.resize(n);
  stats_.last_order = 4;
}

void AdaptiveExponentialIntegrator::reinit(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0,
                                           double initial_step) {
  check_point("AdaptiveExponentialIntegrator::reinit", t0, x0, size());
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step)) {
    std::ostringstream os;
    os << "AdaptiveExponentialIntegrator::reinit: initial_step = " << initial_step << " must be finite and >= 0";
    throw std::invalid_argument(os.str());
  }
  const bool moved = t0 != t_ || x0 != x_;
  t_ = t0;
  x_ = x0;
  // A new point takes L again; a restart in place (an input change) keeps it and the rung.
  stale_ = stale_ || moved;
  lin_here_ = lin_here_ && !moved;
  if (moved) doubling_.end();
  n1_valid_ = false;
  half_valid_ = false;
  in_segment_ = false;
  if (initial_step > 0.0) {
    initial_step_ = initial_step;
    rung_from_initial_step_ = true;
  }
}

void AdaptiveExponentialIntegrator::linearize(double t, const Eigen::VectorXd& x) {
  take_linear_part(*system_, t, x, lin_.L, f_, tmp_, stats_, "AETDRK4");
  lin_.x = x;
  lin_.clear();
  half_valid_ = false;
  stale_ = false;
  lin_here_ = true;
  unusable_ = false;
  n1_valid_ = false;
}

const Etdrk4Matrices& AdaptiveExponentialIntegrator::matrices_for(double h) {
  // Base steps of sample intervals differ by ulps: matrices within 1e-10 of h are h's.
  if (const Etdrk4Matrices* m = lin_.find(h)) return *m;
  const Etdrk4Matrices& m = lin_.matrices_for(h);
  ++stats_.linear_solver_setups;
  if (m.all_finite()) return m;
  // Not a usable linear part (above): this step without one (its first remainder again), L
  // again after it.
  std::ostringstream os;
  os << "the phi functions of the linear part taken at t = " << t_ << " are not finite at the step " << h
     << " s (a Jacobian with a mode growing beyond e^709 over the step); steps taken without a linear part "
        "until the next one";
  if (warnings_.empty() || warnings_.back().rfind("the phi functions", 0) != 0) warnings_.push_back(os.str());
  lin_.L.setZero();
  lin_.clear();
  half_valid_ = false;
  unusable_ = true;
  etdrk4_remainder(evaluator(), t_, x_, lin_, n1_, tmp_);
  const Etdrk4Matrices& zero = lin_.matrices_for(h);
  ++stats_.linear_solver_setups;
  return zero;
}

void AdaptiveExponentialIntegrator::first_remainder() {
  if (stale_) linearize(t_, x_);
  if (n1_valid_) return;
  if (s_.size() == 0) {
    etdrk4_remainder(evaluator(), t_, x_, lin_, n1_, tmp_);
    n1_valid_ = true;
    return;
  }
  system_->scheduling_rhs(t_, x_, n1_, s_);
  ++stats_.rhs_evals;
  if (!n1_.allFinite()) {
    etdrk4_remainder(evaluator(), t_, x_, lin_, n1_, tmp_);  // the same evaluation again, for its message
    return;
  }
  if (!lin_.s_set) {
    lin_.s = s_;  // the first step after linearize() starts at x_L
    lin_.s_set = true;
  } else if ((s_ - lin_.s).cwiseAbs().maxCoeff() > threshold_) {
    linearize(t_, x_);  // n1_ holds f(t, x), which is N at x = x_L
    lin_.s = s_;
    lin_.s_set = true;
    n1_valid_ = true;
    return;
  }
  etdrk4_subtract_linear(lin_, x_, n1_, tmp_);
  n1_valid_ = true;
}

double AdaptiveExponentialIntegrator::error_norm(const Eigen::VectorXd& err, const Eigen::VectorXd& x_start,
                                                 const Eigen::VectorXd& x_end) const {
  double e = 0.0;
  for (Eigen::Index i = 0; i < err.size(); ++i) {
    const double w = atol_[i] + rtol_ * std::max(std::abs(x_start[i]), std::abs(x_end[i]));
    e = std::max(e, std::abs(err[i]) / w);
  }
  return e;
}

int AdaptiveExponentialIntegrator::aligned(int k) const {
  while (k < kMaxRung && pos_ % rung_units(k) != 0) ++k;
  return k;
}

void AdaptiveExponentialIntegrator::step_into(double t, double h, const Eigen::VectorXd& x, const Eigen::VectorXd& n1,
                                              const Etdrk4Matrices& m, Eigen::VectorXd& out) {
  etdrk4_step(evaluator(), t, h, x, n1, lin_, m, out, work_);  // etdrk4_step.hpp
  if (!out.allFinite()) {
    std::ostringstream os;
    os << "the step from t = " << t << " (h = " << h << ") gave a non-finite state";
    throw RecoverableError(os.str());
  }
}

int AdaptiveExponentialIntegrator::rung_after(int k, double e, double order) {
  const double factor = e > 0.0 ? std::clamp(kSafety * std::pow(e, -1.0 / order), kMinFactor, kMaxFactor) : kMaxFactor;
  // The rung of h * factor: k - floor(log2(factor)).
  return k - static_cast<int>(std::floor(std::log2(factor)));
}

void AdaptiveExponentialIntegrator::accept(int k, long steps, double h) {
  pos_ += rung_units(k);
  t_ = pos_ == end_pos_ ? seg_t1_ : seg_t0_ + static_cast<double>(pos_) * (base_h_ / static_cast<double>(kUnits));
  x_.swap(x_next_);
  half_valid_ = false;
  last_doubled_ = false;
  last_checked_ = false;
  stats_.steps += steps;
  stats_.last_step = h;
  n1_valid_ = false;
  lin_here_ = false;
  stale_ = stale_ || unusable_;
}

void AdaptiveExponentialIntegrator::embedded_estimate(const Etdrk4Matrices& m, const Eigen::VectorXd& n1,
                                                      Eigen::VectorXd& err) {
  // e = h (4 phi_3 - phi_2) (N1 + N4 - N2 - N3) of the step just taken (work_): the
  // fourth-order result minus the second-order one (weights phi_1 - 2 phi_2, phi_2, phi_2, 0).
  tmp_ = n1 + work_.n4 - work_.n2 - work_.n3;
  product_sum(err, nullptr, 1.0, {product(m.B4, tmp_)});
}

bool AdaptiveExponentialIntegrator::attempt(int k) {
  const double h = std::ldexp(base_h_, -k);
  first_remainder();  // may take L again
  if (half_valid_ && k == half_rung_) {
    // The first half of the doubled step that failed here is this step: taken already.
    x_next_.swap(x_half_);
    err_.swap(err_half_);
  } else {
    const Etdrk4Matrices& m = matrices_for(h);
    step_into(t_, h, x_, n1_, m, x_next_);
    embedded_estimate(m, n1_, err_);
  }
  half_valid_ = false;
  const double e = error_norm(err_, x_next_);
  const int next = rung_after(k, e, 3.0);  // the estimate is the second-order solution's: err ~ h^3
  passed_ = e <= 1.0;
  if (!passed_) {
    rung_ = std::min(std::max(next, k + 1), kMaxRung);
    return false;
  }
  if (doubling_.active()) return false;  // not trusted alone: the caller doubles this step (accepted_step)
  // Accepted: the fourth-order result; an accepted step never shortens the next one.
  accept(k, 1, h);
  rung_ = std::clamp(next, 0, k);
  return true;
}

void AdaptiveExponentialIntegrator::halves(int k, double& e_first, double& e_second) {
  // Two steps of rung k + 1 from (t_, x_), the first sharing the step's first remainder.
  const double h = std::ldexp(base_h_, -(k + 1));
  const Etdrk4Matrices& m = matrices_for(h);  // may set L = 0 (and n1_ anew): both halves use it
  step_into(t_, h, x_, n1_, m, x_half_);
  embedded_estimate(m, n1_, err_half_);  // kept for a retry at rung k + 1 (attempt)
  e_first = error_norm(err_half_, x_, x_half_);
  const double t_half =
      seg_t0_ + static_cast<double>(pos_ + rung_units(k + 1)) * (base_h_ / static_cast<double>(kUnits));
  etdrk4_remainder(evaluator(), t_half, x_half_, lin_, n1_half_, tmp_);
  step_into(t_half, h, x_half_, n1_half_, m, x_next_);
  embedded_estimate(m, n1_half_, err2_);
  e_second = error_norm(err2_, x_half_, x_next_);
}

bool AdaptiveExponentialIntegrator::calibrated(int k) {
  // Between two checks: the halves alone, their embedded estimates (which go as h^3, the
  // halves' error as h^5) scaled by the last check's ratio.
  first_remainder();
  double e_first = 0.0, e_second = 0.0;
  halves(k, e_first, e_second);
  half_valid_ = false;
  const double e = doubling_.scaled(e_first, e_second);
  err_ = (e_first >= e_second ? err_half_ : err2_) * doubling_.calibration();
  passed_ = e <= 1.0;
  if (!passed_) return false;  // the caller checks these halves (doubled(k, true))
  doubling_.halves_accepted(e, e_first, e_second);
  accept(k, 2, std::ldexp(base_h_, -(k + 1)));
  last_doubled_ = true;
  rung_ = std::clamp(rung_after(k + 1, e, 5.0) - 1, 0, k);
  return true;
}

bool AdaptiveExponentialIntegrator::doubled(int k, bool halves_ready) {
  // The one-step result of rung k from (t_, x_) in x_one_ and the same interval in two steps of
  // rung k + 1 in x_next_ (the first half in x_half_): from attempt(k)'s result and two new
  // halves, or from calibrated(k)'s halves and the one step computed now.
  const double h = std::ldexp(base_h_, -(k + 1));
  double e_first = 0.0, e_second = 0.0;
  if (halves_ready) {
    e_first = error_norm(err_half_, x_, x_half_);
    e_second = error_norm(err2_, x_half_, x_next_);
    const Etdrk4Matrices& m = matrices_for(2.0 * h);
    step_into(t_, 2.0 * h, x_, n1_, m, x_one_);
  } else {
    x_one_.swap(x_next_);
    halves(k, e_first, e_second);
  }
  // The two halves' error (Richardson, order 4), and the one step's (the whole difference).
  err_ = (x_next_ - x_one_) / kRichardsonDivisor;
  const double e = error_norm(err_, x_next_);
  // The scale of the halves' embedded estimates until the next check (calibrated()).
  doubling_.calibrate(e, e_first, e_second, k + 1);
  const int next = rung_after(k + 1, e, 5.0) - 1;  // the halves' local error ~ h^5; the rung of the one step
  if (!(e <= 1.0)) {
    rung_ = std::min(std::max(next, k + 1), kMaxRung);
    half_valid_ = true;
    half_rung_ = k + 1;
    return false;
  }
  // Checks at every doubled step on entering doubling mode, then twice as far apart at each
  // check that stays in it.
  doubling_.check_accepted(e);
  accept(k, 2, h);
  last_doubled_ = true;
  last_checked_ = true;
  rung_ = std::clamp(next, 0, k);
  return true;
}

void AdaptiveExponentialIntegrator::accepted_step(const char* function) {
  int error_failures = 0, recoverable_failures = 0, rejections_here = 0;
  const int k0 = aligned(rung_);
  int k = k0;
  // The next try: rung k's one step; that step doubled (its one-step result in x_next_); between
  // two checks while the steps are doubled, the halves alone; or those halves checked.
  enum class Try { One, Doubled, Calibrated, Check };
  // Only at the base step, and with the scale of its halves: the embedded estimate goes as h^3,
  // the halves' error as h^5, so at a longer step the scaled estimate would be low, at a shorter
  // one high; and below the base step the controller, which may lengthen the next step, needs
  // Richardson's estimate (with the scaled one, measured, it kept a Monte Carlo flight's steps
  // short: 10 a sample over its last second).
  Try next = doubling_.halves_alone(k) ? Try::Calibrated : Try::One;
  for (;;) {
    bool ok = false;
    try {
      ok = next == Try::One ? attempt(k) : next == Try::Calibrated ? calibrated(k) : doubled(k, next == Try::Check);
    } catch (const RecoverableError& e) {
      failure_ = e.what();
      if (++recoverable_failures >= kMaxConvergenceFailures || k >= kMaxRung)
        throw_repeated(function, next == Try::One ? k : k + 1, recoverable_failures);
      next = Try::One;
      ++k;
      continue;
    } catch (const SolverError&) {
      throw;
    } catch (const std::exception& e) {
      // Any other exception of the right-hand side is fatal; it stays reachable as the nested one.
      const std::string cause = e.what();
      SolverError err("AETDRK4", function, kRhsFailed, flag("RHSFUNC_FAIL"), t_,
                      "The right-hand side routine failed in an unrecoverable manner.", cause);
      std::throw_with_nested(err);
    }
    if (ok) return;
    if (next == Try::Calibrated) {
      // The calibrated estimate failed: the one step is computed and Richardson judges the halves.
      next = Try::Check;
      continue;
    }
    if (next == Try::One) {
      // The one step was not accepted: its embedded estimate failed (passed_ false), or passed
      // where it is not trusted alone (doubling_.active()).
      if (probing_) {
        // Whether the new L passed the step its predecessor failed: if not, the rejections
        // were not L's (an input jump's transient), and the amortized rule waits twice as long.
        probing_ = false;
        relinearization_interval_ = passed_
                                        ? std::max(kStepsPerRejectionRelinearization, relinearization_interval_ / 2)
                                        : std::min(kMaxStepsPerRejectionRelinearization, 2 * relinearization_interval_);
      }
      if (!passed_) {
        ++stats_.error_test_failures;
        // Not while the steps are doubled: there the embedded estimate fails by its own excess
        // (an input jump's coning transient, whose quadratic terms no L holds).
        if (!doubling_.active() && relinearize_at_rejection(rejections_here)) {
          k = k0;
          continue;
        }
      }
      if (k < kMaxRung) {
        // The same interval in two halves, judged by the difference of the two results.
        next = Try::Doubled;
        continue;
      }
    } else {
      // A doubled step rejected: its error is real, L may be out of date.
      next = Try::One;
      ++stats_.error_test_failures;
      if (relinearize_at_rejection(rejections_here)) {
        k = k0;
        continue;
      }
    }
    if (++error_failures >= kMaxErrorTestFailures || k >= kMaxRung) {
      std::ostringstream os;
      os << "At t = " << t_ << " and h = " << std::ldexp(base_h_, -k)
         << ", the error test failed repeatedly or with |h| = hmin.";
      std::ostringstream cause;
      cause << error_failures << " rejections in a row; the smallest step is the base step " << base_h_ << " s over 2^"
            << kMaxRung;
      throw SolverError("AETDRK4", function, kErrFailure, flag("ERR_FAILURE"), t_, os.str(), cause.str());
    }
    k = rung_;
  }
}

bool AdaptiveExponentialIntegrator::relinearize_at_rejection(int& rejections_here) {
  // Rejected where L was not taken (twice, or once with the Jacobians amortized): L is out of
  // date; take it here, the caller tries again.
  if (lin_here_ || unusable_) return false;
  const bool amortized = stats_.steps >= relinearization_interval_ * stats_.jac_evals;
  if (!(++rejections_here >= kRejectionsBeforeRelinearization || amortized)) return false;
  linearize(t_, x_);
  probing_ = true;
  return true;
}

void AdaptiveExponentialIntegrator::throw_repeated(const char* function, int k, int failures) const {
  std::ostringstream os;
  os << "At t = " << t_ << ", the right-hand side failed recoverably " << failures << " times, down to a step of "
     << std::ldexp(base_h_, -k) << " s.";
  throw SolverError("AETDRK4", function, kRepeatedRecoverable, flag("REPTD_RHSFUNC_ERR"), t_, os.str(), failure_);
}

void AdaptiveExponentialIntegrator::begin_segment(double t_end) {
  // The fewest equal base steps of at most max_step (one if unbounded); a span a rounding
  // error above a whole number of steps takes no extra step.
  long n = 1;
  if (max_step_ > 0.0) {
    const double whole = std::ceil((t_end - t_) / max_step_ * (1.0 - 1e-12));
    if (!(whole <= static_cast<double>(max_steps_))) too_much_work(t_end);
    n = std::max(1L, static_cast<long>(whole));
  }
  seg_t0_ = t_;
  seg_t1_ = t_end;
  base_h_ = (t_end - t_) / static_cast<double>(n);
  pos_ = 0;
  end_pos_ = n * kUnits;
  in_segment_ = true;
  if (rung_from_initial_step_) {
    rung_ = 0;
    if (initial_step_ > 0.0 && initial_step_ < base_h_)
      rung_ = std::min(kMaxRung, static_cast<int>(std::ceil(std::log2(base_h_ / initial_step_))));
    rung_from_initial_step_ = false;
  }
}

const Eigen::VectorXd& AdaptiveExponentialIntegrator::advance_to(double t_out, bool /*stop*/) {
  check_advance(t_out);
  if (t_out == t_) return x_;
  begin_segment(t_out);
  const long steps0 = stats_.steps;
  long tries = 0;
  while (pos_ < end_pos_) {
    // No step begins once max_steps were taken (a doubled step is two).
    if (stats_.steps - steps0 >= max_steps_) {
      in_segment_ = false;
      too_much_work(t_out);
    }
    try {
      if (++tries % poll_steps() == 0) poll_interrupt();  // Ctrl-C inside a long interval
      accepted_step("advance_to");
    } catch (...) {
      in_segment_ = false;
      throw;
    }
  }
  in_segment_ = false;
  return x_;
}

void AdaptiveExponentialIntegrator::step_toward(double t_final) {
  // One accepted step of the ladder of [t_, t_final] (solve_steps' one-step mode).
  if (!in_segment_ || seg_t1_ != t_final) begin_segment(t_final);
  try {
    accepted_step("step");
  } catch (...) {
    in_segment_ = false;
    throw;
  }
  if (pos_ == end_pos_) in_segment_ = false;
}

void AdaptiveExponentialIntegrator::too_much_work(double t_final) {
  std::ostringstream os;
  os << "At t = " << t_ << ", mxstep steps taken before reaching tout.";
  std::ostringstream cause;
  cause << "mxstep = " << max_steps_ << " steps do not reach t = " << t_final;
  throw SolverError("AETDRK4", "advance_to", kTooMuchWork, flag("TOO_MUCH_WORK"), t_, os.str(), cause.str());
}

}  // namespace simmodheli
