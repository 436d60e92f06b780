#pragma once
// The step-doubling mode of the adaptive ETDRK4 (adaptive_exponential_integrator.hpp): where
// the embedded estimate failed and the one step's Richardson estimate did not pass
// kDoublingExit, every step is two halves. The one step then serves only as a check: at every
// doubled step of an episode until kChecksBeforeCalibrated more than one have stayed in the
// mode, then at every 2nd, 4th, ... up to every kMaxCheckInterval-th. Between two checks the
// halves go alone, their embedded estimates scaled by the last check's ratio of Richardson's
// estimate to them (calibration()). Step doubling: Hairer, Norsett & Wanner, Solving Ordinary
// Differential Equations I, sec. II.4. The state of that mode, in one place; the integrator
// asks it what the next try is and tells it what each doubled step found.
#include <algorithm>
#include <cmath>

namespace simmodheli {

class StepDoubling {
 public:
  /// The error of two half steps of a method of order p is (two halves - one step) / (2^p - 1).
  static constexpr double kRichardsonDivisor = 15.0;
  /// The embedded estimate decides alone again once a doubled step's one-step result was within
  /// this fraction of the tolerance (its error is then about that: the difference measures it
  /// to within 25 % on the reference cases, docs/integrators.md).
  static constexpr double kDoublingExit = 0.2;
  /// The halves' embedded estimates between two checks are scaled by the last check's ratio of
  /// Richardson's estimate to them, but never by less than this (a check where the halves'
  /// error vanished does not switch their test off), nor more than 1; and the next check's
  /// ratio lowers the scale at most by half (one sample's low ratio does not carry alone).
  static constexpr double kMinCalibration = 1.0 / 256.0;
  /// The checks stay at every doubled step until this many more than one have stayed in
  /// doubling mode (then every 2nd, 4th, ...): a short episode (a transient that ends within a
  /// few steps) is checked at every step, so its end is found at once (measured: the skids'
  /// take-off and landing took 20 % more evaluations when the checks thinned out from the
  /// first, bench_accuracy.py).
  static constexpr int kChecksBeforeCalibrated = 2;
  /// Between two checks the next step is a check where the halves' embedded estimates say that
  /// the one step's would pass: it is this many times theirs or less (2^3 where the steps are
  /// in the asymptotic range, where the estimate goes as h^3; 2.3 under sensor noise, measured;
  /// bench_error_estimates.py).
  static constexpr double kEmbeddedPerHalving = 4.0;
  /// While the steps are doubled, the one step is computed at least every this many doubled
  /// steps.
  static constexpr int kMaxCheckInterval = 16;

  /// Every step is doubled (the embedded estimate is not trusted alone).
  bool active() const { return active_; }
  /// The scale of the halves' embedded estimates between two checks (1 before the first).
  double calibration() const { return calibration_; }
  /// Doubled steps from one check to the next (counting up from 1 - kChecksBeforeCalibrated
  /// to 1 over an episode's first checks, then 2, 4, ... kMaxCheckInterval).
  int check_interval() const { return check_interval_; }

  /// Whether the next step of rung k goes as the halves alone: while doubling, between two
  /// checks, and only at the base step (k == 0) with the scale of its own halves (the embedded
  /// estimate goes as h^3, the halves' error as h^5, so at another step the scale is wrong).
  bool halves_alone(int k) const {
    return active_ && since_check_ + 1 < check_interval_ && k == 0 && calibration_rung_ == 1;
  }

  /// The error norm of halves that go alone: the larger of their embedded estimates' norms,
  /// scaled.
  double scaled(double e_first, double e_second) const { return calibration_ * std::max(e_first, e_second); }

  /// Halves that went alone were accepted, with the scaled error e and their own estimates'
  /// norms: the next step is a check where the one step would now pass kDoublingExit or its
  /// embedded estimate would pass, so that the episode's end is found without waiting.
  void halves_accepted(double e, double e_first, double e_second) {
    ++since_check_;
    if (kRichardsonDivisor * e <= kDoublingExit || kEmbeddedPerHalving * std::max(e_first, e_second) <= 1.0)
      since_check_ = check_interval_;
  }

  /// A check (the one step and two halves of rung k + 1): Richardson's error norm e over the
  /// halves' embedded estimates gives the new scale (lowered at most by half).
  void calibrate(double e, double e_first, double e_second, int half_rung) {
    ratio_ = e / std::max(e_first, e_second);
    const double lowest = std::max(kMinCalibration, 0.5 * calibration_);
    calibration_ = std::isfinite(ratio_) ? std::clamp(ratio_, lowest, 1.0) : 1.0;
    calibration_rung_ = half_rung;
  }

  /// The checked step (calibrate() first) was accepted with Richardson's error norm e: the
  /// mode goes on while the one step was beyond kDoublingExit; the checks thin out while it
  /// stays, and a new episode starts with the scale of this check alone.
  void check_accepted(double e) {
    const bool stays = active_;
    active_ = kRichardsonDivisor * e > kDoublingExit;
    if (!(active_ && stays))
      check_interval_ = 1 - kChecksBeforeCalibrated;
    else
      check_interval_ = check_interval_ < 1 ? check_interval_ + 1 : std::min(2 * check_interval_, kMaxCheckInterval);
    since_check_ = 0;
    if (!stays) calibration_ = std::isfinite(ratio_) ? std::clamp(ratio_, kMinCalibration, 1.0) : 1.0;
  }

  /// A restart elsewhere (a new point) ends the mode.
  void end() { active_ = false; }

 private:
  bool active_ = false;
  int check_interval_ = 1;
  int since_check_ = 0;       // doubled steps accepted since the last check
  double calibration_ = 1.0;  // Richardson's estimate over the halves' embedded ones at the last check
  int calibration_rung_ = 0;  // the rung of those halves
  double ratio_ = 1.0;        // the last check's unclamped ratio
};

}  // namespace simmodheli
