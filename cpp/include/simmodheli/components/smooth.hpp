#pragma once
// C1 regularisations of the nonsmooth functions of the drivetrain, the landing gear and
// the servos (saturation, max, ramp), for CVODE: its BDF error control and Newton
// iteration with the exact Jacobian need a right-hand side whose Jacobian is continuous.
// Each is exact outside a band of width `band` around its kink and a quadratic blend
// inside it, so a signal well inside its limits sees no change at all (no loss of small-
// signal gain, unlike tanh-like saturations). Templated on the scalar (exact AD).
#include "simmodheli/autodiff.hpp"

namespace simmodheli {

/// max(x, 0) rounded over |x| < band: 0 below -band, x above band, (x + band)^2 / (4 band)
/// between (value and slope continuous). band > 0.
template <class S>
S smooth_ramp(const S& x, double band) {
  const double xv = value_of(x);
  if (xv <= -band) return S(0.0) * x;
  if (xv >= band) return x;
  const S t = x + S(band);
  return t * t / S(4.0 * band);
}

/// max(x, 0) rounded on the positive side only: exactly 0 for x <= 0 (nothing acts at a
/// distance: no contact force above the ground, no engine torque at a cut throttle),
/// exactly x for x >= band, x (1 - (1 - x/band)^2) between (value and slope continuous).
template <class S>
S smooth_positive(const S& x, double band) {
  const double xv = value_of(x);
  if (xv <= 0.0) return S(0.0) * x;
  if (xv >= band) return x;
  const S t = S(1.0) - x / S(band);
  return x * (S(1.0) - t * t);
}

/// min(max(x, lo), hi) rounded over a band of width 2 band at each limit: exact inside
/// [lo + band, hi - band] and outside the limits by more than band. Needs hi - lo >= 4 band.
template <class S>
S smooth_clip(const S& x, double lo, double hi, double band) {
  const double xv = value_of(x);
  if (xv > lo + band && xv < hi - band) return x;
  if (xv >= hi + band) return S(0.0) * x + S(hi);
  if (xv <= lo - band) return S(0.0) * x + S(lo);
  // x - ramp(x - hi) at the upper limit, x + ramp(lo - x) at the lower one.
  if (xv >= hi - band) return x - smooth_ramp<S>(x - S(hi), band);
  return x + smooth_ramp<S>(S(lo) - x, band);
}

/// The C1 smoothstep 0 -> 1 for x in [0, 1]: 3 x^2 - 2 x^3 (0 below, 1 above).
template <class S>
S smoothstep(const S& x) {
  const double xv = value_of(x);
  if (xv <= 0.0) return S(0.0) * x;
  if (xv >= 1.0) return S(0.0) * x + S(1.0);
  return x * x * (S(3.0) - S(2.0) * x);
}

}  // namespace simmodheli
