#pragma once
// Uniform induced inflow from momentum theory combined with blade-element theory.
//
// Momentum theory (Glauert): C_T = 2 lambda0 sqrt(mu^2 + (lambda0 - mu_z)^2), with
// lambda0 the induced inflow (positive down through the disc) and mu_z the normal
// velocity ratio (positive down along the shaft, i.e. descent is mu_z > 0). Its
// normal-working branch covers climb, hover and forward flight; in axial descent the
// windmill-brake branch applies below V_d = -2 v_h, and between the two (vortex ring and
// turbulent wake states) an empirical curve (Leishman, Principles of Helicopter
// Aerodynamics, 2nd ed. 2006, sec. 2.14, fit to the data of Castles & Gray and others)
// is used, shifted by a quadratic so that it meets both momentum branches: with the
// value and slope of the normal-working branch at V_c = 0 (so the model is smooth, C1,
// through hover) and the value of the windmill-brake branch at V_c = -2 v_h, where that
// branch's slope is infinite; a cubic joins the two with value and slope (C1) over
// -2.2 v_h < V_c < -2 v_h. Negative thrust is the mirror image (odd in C_T, mu_z, lambda0:
// the working state is that of the rotor turned over; docs/model.md sec. 6).
//
// In descent the vortex-ring state is Johnson's model (vortex_ring.hpp; W. Johnson, "Model
// for Vortex Ring State Influence on Rotorcraft Flight Dynamics", NASA TP-2005-213477,
// 2005), on the velocities scaled by the hover induced velocity: below -0.2 v_h at edgewise
// speeds below 1.25 v_h; it uses the axial curve above as its deep-descent baseline and
// Glauert's root only where that root is unique (edgewise speed above 0.62 v_h, or
// descent rates below 1.75 v_h).
// The combined fixed point with the blade-element thrust C_T(lambda0) exists and is unique
// (the residual increases and is unbounded both ways); it is solved to convergence by
// Newton's method safeguarded by bisection (SafeguardedNewton, rtsafe: cannot stall). For
// automatic-differentiation scalars the converged value is refined by one Newton step
// in the AD type, which gives the exact derivatives (implicit function theorem).
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "simmodheli/autodiff.hpp"

namespace simmodheli {

namespace inflow_detail {
// Leishman's empirical vortex-ring curve v_i/v_h = kappa + k1 x + k2 x^2 + k3 x^3 + k4 x^4,
// x = V_c / v_h in [-2, 0].
inline constexpr double kK0 = 1.15, kK1 = -1.125, kK2 = -1.372, kK3 = -1.718, kK4 = -0.655;
constexpr double leishman(double x) { return kK0 + x * (kK1 + x * (kK2 + x * (kK3 + x * kK4))); }
constexpr double leishman_slope(double x) { return kK1 + x * (2.0 * kK2 + x * (3.0 * kK3 + x * 4.0 * kK4)); }
// Shift q(x) = a + b x + c x^2 of the curve: P(0) - q(0) = 1, P'(0) - q'(0) = -1/2 (the
// slope of the normal-working branch at hover), P(-2) - q(-2) = 1 (the windmill-brake value).
inline constexpr double kShiftA = leishman(0.0) - 1.0, kShiftB = kK1 + 0.5,
                        kShiftC = (leishman(-2.0) - 1.0 - kShiftA + 2.0 * kShiftB) / 4.0;
/// The climb ratio from which on the windmill-brake branch of momentum theory applies. At
/// Xc = -2 its slope is infinite; between kWindmillJoin and -2 a cubic (Hermite) joins it
/// to the vortex-ring curve with the value and slope of each (C1), monotone by the
/// Fritsch-Carlson condition (end slopes 0.39 and 2.29 times the secant: a^2 + b^2 <= 9).
inline constexpr double kWindmillJoin = -2.2;
}  // namespace inflow_detail

namespace inflow_detail {
/// A value with its derivative along one direction, in plain doubles: the scalar of the
/// nested iteration's residual (solve_inflow), whose only direction is its variable. The
/// inflow models are templates on it as on the AD scalars; their Glauert roots get the
/// implicit-function slope (refined_root) in place of the AD types' Newton step, so the
/// values are the double model's own, operation for operation.
struct Slope {
  double v = 0.0, d = 0.0;
  constexpr explicit Slope(double value = 0.0, double slope = 0.0) : v(value), d(slope) {}
};
constexpr Slope operator+(const Slope& a, const Slope& b) { return Slope(a.v + b.v, a.d + b.d); }
constexpr Slope operator-(const Slope& a, const Slope& b) { return Slope(a.v - b.v, a.d - b.d); }
constexpr Slope operator*(const Slope& a, const Slope& b) { return Slope(a.v * b.v, a.d * b.v + a.v * b.d); }
constexpr Slope operator/(const Slope& a, const Slope& b) {
  const double q = a.v / b.v;
  return Slope(q, (a.d - q * b.d) / b.v);
}
constexpr Slope operator-(const Slope& a) { return Slope(-a.v, -a.d); }
inline Slope& operator*=(Slope& a, const Slope& b) { return a = a * b; }
inline Slope sqrt(const Slope& a) {
  const double r = std::sqrt(a.v);
  return Slope(r, a.d / (2.0 * r));
}
}  // namespace inflow_detail
inline double value_of(const inflow_detail::Slope& a) { return a.v; }

namespace inflow_detail {
/// The root x0 of a residual R(x, p) (at the plain values) with the derivatives of x(p):
/// R is given at x0 in the scalar type (its derivatives are R's partials in the parameters)
/// with its slope dR/dx. Doubles: x0. AD scalars: one Newton step in the AD type, x0 - R /
/// slope (the value refined, the derivatives exact by the implicit function theorem).
/// Slope: x0 with the implicit-function slope -R_p / R_x.
template <class S>
S refined_root(double x0, const S& residual, double slope) {
  if constexpr (std::is_same_v<S, double>) {
    return x0;
  } else if constexpr (std::is_same_v<S, Slope>) {
    return Slope(x0, -residual.d / slope);
  } else {
    return S(x0) - residual / S(slope);
  }
}
}  // namespace inflow_detail

/// Axial-flight induced velocity ratio x = v_i / v_h as a function of the climb ratio
/// Xc = V_c / v_h (climb positive), continuous with its slope (C1) over all states.
/// Template on the scalar.
template <class S>
S axial_inflow_ratio(const S& Xc) {
  using std::sqrt;
  using namespace inflow_detail;
  const double xc = value_of(Xc);
  // Both momentum branches in the form without cancellation: the roots of x^2 + Xc x = 1
  // (climb) and x^2 + Xc x = -1 (windmill brake) have the product -1 and 1, so the small
  // root is 1 / (the large one). The difference form -Xc/2 -+ sqrt(Xc^2/4 -+ 1) loses all
  // its digits, and its derivative, once |Xc| ~ 1e8 (a near-zero thrust in a fast climb or
  // descent, lambda_h -> 0), where x ~ 1/|Xc|.
  if (xc >= 0.0) return S(1.0) / (Xc / S(2.0) + sqrt(Xc * Xc / S(4.0) + S(1.0)));             // normal working state
  if (xc <= kWindmillJoin) return S(1.0) / (-Xc / S(2.0) + sqrt(Xc * Xc / S(4.0) - S(1.0)));  // windmill brake
  if (xc < -2.0) {
    // Hermite cubic from the windmill-brake branch at kWindmillJoin (value y0, slope m0) to
    // the vortex-ring curve at -2 (value 1, slope m1).
    constexpr double x0 = kWindmillJoin, len = -2.0 - x0;
    const double r0 = std::sqrt(x0 * x0 / 4.0 - 1.0);
    const double y0 = -x0 / 2.0 - r0, m0 = -0.5 - x0 / (4.0 * r0);
    constexpr double m1 = leishman_slope(-2.0) - (kShiftB - 4.0 * kShiftC);
    const S t = (Xc - S(x0)) / S(len), t2 = t * t, t3 = t2 * t;
    return S(y0) * (S(2.0) * t3 - S(3.0) * t2 + S(1.0)) + S(len * m0) * (t3 - S(2.0) * t2 + t) +
           (S(3.0) * t2 - S(2.0) * t3) + S(len * m1) * (t3 - t2);
  }
  const S poly = S(kK0) + Xc * (S(kK1) + Xc * (S(kK2) + Xc * (S(kK3) + Xc * S(kK4))));
  return poly - (S(kShiftA) + Xc * (S(kShiftB) + Xc * S(kShiftC)));  // vortex ring, turbulent wake
}

/// Glauert's equation 2 lambda sqrt(mu^2 + (lambda - mu_z)^2) = CT, CT > 0: its largest
/// root (the normal-working branch), by Halley's method safeguarded by bisection on
/// [0, max(mu_z, 0) + sqrt(CT/2)]. Returns the root and d(lhs)/d(lambda) there. The root
/// is unique unless mu < 0.62 lambda_h and mu_z > 1.75 lambda_h (lambda_h = sqrt(CT/2);
/// steep descent at low edgewise speed), where the axial model takes over. start: a warm
/// start (the root of a nearby problem) if inside the bracket, else the cold start
/// inflow_detail::glauert_start. evaluations: if given, the number of residual evaluations.
std::pair<double, double> glauert_inflow(double CT, double mu2, double mu_z, double start = 0.0,
                                         int* evaluations = nullptr);

namespace inflow_detail {
/// glauert_inflow's cold start at lambda_h^2 = CT/2: exact in hover, in axial flight and at
/// mu_z = 0, with the root's slope in mu_z there; in descent the better (in momentum thrust)
/// of that and an estimate of the windmill-brake side's root.
double glauert_start(double lh2, double mu2, double mu_z);

/// A warm start for one Glauert root inside momentum_inflow, carried across the nested
/// iteration's iterates (whose arguments converge): the last root f(Y2, X) in units of
/// lambda_h with its slopes, so the next start is the root's first-order Taylor estimate
/// (an error of the square of the change: one or two Halley steps).
struct GlauertWarmStart {
  double Y2 = 0.0, X = 0.0, f = 0.0, fY = 0.0, fX = 0.0;  // f = 0: none yet
  double start(double y2, double x) const { return f > 0.0 ? f + fY * (y2 - Y2) + fX * (x - X) : 0.0; }
  /// Stores the root f of f^2 (Y2 + (X + f)^2) = 1, with its slopes from the implicit form.
  void store(double y2, double x, double root) {
    const double g = x + root, den = 2.0 * root * (y2 + g * g) + 2.0 * root * root * g;
    if (!(root > 0.0) || !(den > 0.0)) {
      f = 0.0;
      return;
    }
    Y2 = y2;
    X = x;
    f = root;
    fY = -root * root / den;
    fX = -2.0 * root * root * g / den;
  }
};
/// The warm starts of momentum_inflow's Glauert roots: at the point itself and at the
/// vortex-ring model's nodes D, N, X and E (vortex_ring.hpp).
struct InflowWarmStarts {
  GlauertWarmStart point, D, N, X, E;
};
}  // namespace inflow_detail

// The vortex-ring model (vortex_ring.hpp, included at the end of this file).
inline bool vortex_ring_applies(double mu2, double mu_z, double lh2);
template <class S>
S vortex_ring_ratio(const S& Y2, const S& X, inflow_detail::InflowWarmStarts* warm = nullptr);

/// The inflow model lambda0(CT, mu^2, mu_z): Glauert's normal-working branch in climb,
/// hover and forward flight; in descent below -0.2 v_h at edgewise speeds below 1.25 v_h
/// Johnson's vortex-ring model lambda_h * vortex_ring_ratio(mu^2/lambda_h^2,
/// -mu_z/lambda_h), lambda_h = sqrt(CT/2) (vortex_ring.hpp). Odd in
/// (CT, mu_z, lambda0). For AD scalars the Glauert root is refined by one Newton step in
/// the AD type (exact first derivatives by the implicit function theorem). warm: the warm
/// starts of its Glauert roots (a sequence of nearby calls, as in solve_inflow), or null.
template <class S>
S momentum_inflow(const S& CT, const S& mu2, const S& mu_z, inflow_detail::InflowWarmStarts* warm = nullptr) {
  using std::sqrt;
  const double ct = value_of(CT);
  if (ct == 0.0) {
    // No thrust, no inflow. Its slope is momentum theory's limit on both sides of CT = 0,
    // d lambda0 / d CT = 1 / (2 sqrt(mu^2 + mu_z^2)) (climb, Glauert and windmill brake
    // alike); infinite in still air, where it is taken as 0 (docs/model.md sec. 13).
    const double v = std::sqrt(value_of(mu2) + value_of(mu_z) * value_of(mu_z));
    if (v > 0.0) return CT / S(2.0 * v);
    return S(0.0) * CT;
  }
  const double sg = ct > 0.0 ? 1.0 : -1.0;
  const S ctp = S(sg) * CT, mzp = S(sg) * mu_z;
  if (value_of(mzp) > 0.0 && vortex_ring_applies(value_of(mu2), value_of(mzp), 0.5 * sg * ct)) {
    // Johnson's model, which solves for Glauert's root itself where it uses it.
    const S lh2 = ctp / S(2.0), lh = sqrt(lh2);
    return S(sg) * lh * vortex_ring_ratio<S>(S(mu2 / lh2), S(-mzp / lh), warm);
  }
  // Glauert's root, warm-started in units of lambda_h (Y2 = mu^2 / lambda_h^2, X = -mu_z / lambda_h).
  const double lhv = std::sqrt(0.5 * sg * ct), y2v = value_of(mu2) / (lhv * lhv), xv = -sg * value_of(mu_z) / lhv;
  const double l_warm = warm ? lhv * warm->point.start(y2v, xv) : 0.0;
  const auto [lg, dG] = glauert_inflow(sg * ct, value_of(mu2), sg * value_of(mu_z), l_warm);
  if (warm) warm->point.store(y2v, xv, lg / lhv);
  if constexpr (std::is_same_v<S, double>) {
    (void)dG;
    return sg * lg;
  } else {
    // dG vanishes only at zero thrust in exact hover, where momentum theory's inflow
    // sqrt(CT/2) has an infinite slope; the floor keeps the derivative finite there.
    const double dGs = std::max(dG, 1e-9);
    const S l0(lg);
    const S d = l0 - mzp;
    return S(sg) * inflow_detail::refined_root<S>(lg, S(2.0) * l0 * sqrt(mu2 + d * d) - ctp, dGs);
  }
}

namespace inflow_detail {
[[noreturn]] void fail(const char* who, double CT, double residual, int iterations);

/// Tolerances of the inflow iterations: converged when |residual| <= eps max(|C_T|,
/// kThrustFloor) or the step (or the bracket) <= eps max(|x|, kInflowFloor), eps = 4 machine
/// epsilons; the floors make the tolerance absolute near zero thrust and inflow, where the
/// residual cannot fall below the rounding of the blade-element terms that cancel there.
inline constexpr double kThrustFloor = 1e-4, kInflowFloor = 1e-4;
/// The iteration cap of every inflow iteration: above the worst case of the safeguarded
/// Newton iteration (a few steps to find the bracket, then the step or the bracket at
/// least halves every other iteration: about 2 log2(1 / (eps kInflowFloor)) = 126
/// iterations down to the tolerance), never reached in practice (5-30).
inline constexpr int kMaxIterations = 250;

/// Newton's method on a residual r(x) that increases through its root, safeguarded by
/// bisection as Numerical Recipes' rtsafe (Press et al., Numerical Recipes, 3rd ed., 2007,
/// sec. 9.4). Inside a bracket lo < x < hi (r(lo) < 0 < r(hi)) a Newton step is taken only
/// if it stays inside and is at most half the step before last, otherwise the bracket is
/// bisected: Newton steps that cycle across the root (where the slope changes fast, as at
/// the steep windmill-brake end of the axial inflow curve) cannot stall it, since the step
/// or the bracket halves at least every other iteration. Before a bracket exists the steps
/// go towards the root: Newton's, at most 4 max(|x|, scale), or that much when the slope is
/// not positive, so a bracket is found after a few steps of geometric growth. One
/// mechanism for every inflow iteration (glauert_inflow, solve_inflow_direct, solve_inflow).
/// Curvature: whether next() corrects Newton's step by the curvature of the last two slopes
/// (the nested iteration of solve_inflow, whose evaluations are costly).
template <bool Curvature>
class BasicSafeguardedNewton {
 public:
  explicit BasicSafeguardedNewton(double scale, double lo = -HUGE_VAL, double hi = HUGE_VAL)
      : lo_(lo), hi_(hi), scale_(scale) {}
  /// The next iterate from x, where the residual is r (not 0) with slope d.
  double next(double x, double r, double d) {
    x_before_ = x_last_;
    d_before_ = d_last_;
    x_last_ = x;
    d_last_ = d;
    if (r < 0.0)
      lo_ = std::max(lo_, x);
    else
      hi_ = std::min(hi_, x);
    double newton = (d > 0.0 && std::isfinite(d)) ? x - r / d : HUGE_VAL;
    if (Curvature && newton != HUGE_VAL && x != x_before_ && std::isfinite(d_before_)) {
      // Newton's step corrected by the curvature from this slope and the one before (the
      // root of the residual's quadratic model: Halley's step with a secant r''), the
      // factor kept within [1/2, 2] as in glauert_inflow. From a Newton error e the error
      // is about |r''' / r'| e^2 |x - x_before| instead of |r'' / r'| e^2: one step fewer.
      const double c = (d - d_before_) / (x - x_before_), dn = -r / d, q = 1.0 + c * dn / (2.0 * d);
      if (q >= 0.5 && q <= 2.0) newton = x + dn / q;
    }
    double n;
    if (bracketed()) {
      const bool take = newton > lo_ && newton < hi_ && std::abs(newton - x) <= 0.5 * step_before_;
      n = take ? newton : 0.5 * (lo_ + hi_);
    } else {
      const double cap = 4.0 * std::max(std::abs(x), scale_);
      n = std::abs(newton - x) <= cap ? newton : (r < 0.0 ? x + cap : x - cap);
    }
    step_before_ = step_;
    step_ = std::abs(n - x);
    newton_step_ = n == newton;
    return n;
  }
  /// Whether the last next() step, Newton's (or with Curvature the corrected one, whose
  /// error is smaller than the estimate below), from x to next (the residual's slope d at x
  /// and at the iterate before, both given to next()) has converged without evaluating the
  /// residual at next: a step of at most 1e-8 max(|next|, floor) whose error, about
  /// |r'' / (2 r')| (next - x)^2 with r'' from the two slopes, is ten times below done()'s
  /// tolerance eps max(|next|, floor). (Quadratic convergence makes the last evaluation of
  /// an iteration only a confirmation; this saves it. The step's bound keeps quantities
  /// taken to first order along it, whose curvature differs from r's, at rounding level too.)
  bool converged_step(double next, double eps, double floor) const {
    if (!newton_step_ || !(x_last_ != x_before_) || !std::isfinite(d_before_)) return false;
    const double step = next - x_last_, curvature = (d_last_ - d_before_) / (x_last_ - x_before_),
                 scale = std::max(std::abs(next), floor);
    return std::abs(step) <= 1e-8 * scale &&
           10.0 * std::abs(curvature) * step * step <= 2.0 * std::abs(d_last_) * eps * scale;
  }
  bool bracketed() const { return std::isfinite(lo_) && std::isfinite(hi_); }
  /// Whether the step from x to next, or the bracket, has shrunk to eps max(|x|, floor).
  bool done(double next, double x, double eps, double floor) const {
    const double tol = eps * std::max(std::abs(x), floor);
    return std::abs(next - x) <= tol || (bracketed() && hi_ - lo_ <= tol);
  }

 private:
  double lo_, hi_, scale_;
  double step_ = HUGE_VAL, step_before_ = HUGE_VAL;  // the last step and the one before
  bool newton_step_ = false;
  // The iterates and slopes of the last two next() calls (converged_step's curvature).
  double x_last_ = 0.0, d_last_ = HUGE_VAL, x_before_ = 0.0, d_before_ = HUGE_VAL;
};
using SafeguardedNewton = BasicSafeguardedNewton<false>;

/// Momentum theory's thrust at the inflow l, C_T = 2 l sqrt(mu^2 + (l - mu_z)^2) (odd in
/// (C_T, l, mu_z)), with its slope dC_T/dl; at sqrt(...) = 0 (exact hover at l = mu_z) the
/// slope 2 l (l - mu_z) / sqrt(...) is taken as its limit along the axis, 0.
inline double momentum_thrust(double l, double mu2, double mu_z, double& slope) {
  const double d = l - mu_z, s = std::sqrt(mu2 + d * d);
  slope = 2.0 * s + (s > 0.0 ? 2.0 * l * d / s : 0.0);
  return 2.0 * l * s;
}
template <class S>
S momentum_thrust(const S& l, const S& mu2, const S& mu_z) {
  using std::sqrt;
  const S d = l - mu_z;
  const S q = mu2 + d * d;
  if (!(value_of(q) > 0.0)) return S(0.0) * l;  // sqrt's slope is infinite at 0: the limit, 0
  return S(2.0) * l * sqrt(q);
}

/// The nested iteration's variable: C_T = 2 s sqrt(s^2 + v^2), v^2 = mu^2 + mu_z^2 (odd,
/// increasing, smooth; momentum theory's thrust at the inflow s in hover or level flight),
/// with its slope dC_T/ds in ds; and its inverse.
inline double thrust_of_s(double s, double v2, double& ds) {
  const double q = std::sqrt(s * s + v2);
  ds = q > 0.0 ? 2.0 * q + 2.0 * s * s / q : 0.0;
  return 2.0 * s * q;
}
inline double s_of_thrust(double CT, double v2) {
  return std::copysign(std::sqrt(0.5 * (std::sqrt(v2 * v2 + CT * CT) - v2)), CT);
}

/// The start of the direct iteration (solve_inflow_direct). From the blade-element thrust
/// at lambda0 = 0, taken as the affine a - b lambda0 (exact for the tail rotor, and for the
/// main rotor but for its wake skew): the root l_h of momentum theory's axial form
/// 2 l (l - mu_z) = a - b l (exact in axial flight), then passes of the fixed point
/// l = a / (2 S(l) + b), S(l) = sqrt(mu^2 + (l - mu_z)^2), from l_h (the affine problem's
/// root): one (exact in axial flight, and in forward flight as l_h -> l), three where
/// mu > l_h (in forward flight S varies slowly with l: they leave an error of a few 1e-4
/// and save one evaluation of the thrust); by symmetry (odd in a, mu_z and l) the
/// same for negative thrust. Where that is undefined (a thrust not decreasing with the
/// inflow, not finite), glauert_inflow's own start at CT_guess.
template <class ThrustValues>
double direct_start(const ThrustValues& thrust_values, double m2, double mz, double CT_guess) {
  using A = AutoDiff<1>;
  const A t0 = thrust_values(A(0.0, Eigen::Matrix<double, 1, 1>::Ones()));
  const double a = t0.value(), b = -t0.derivatives()(0);
  if (std::isfinite(a) && std::isfinite(b) && b > 0.0) {
    const double sg = a < 0.0 ? -1.0 : 1.0, ap = sg * a, mzp = sg * mz;
    const double B = b - 2.0 * mzp;
    const double lh = 0.25 * (std::sqrt(B * B + 8.0 * ap) - B);
    // One pass is exact in axial flight; more pay only where S varies slowly with l, in
    // forward flight (each is a square root and a division in series: slow in time).
    const int passes = m2 > lh * lh ? 3 : 1;
    double l = lh;
    for (int k = 0; k < passes; ++k) l = ap / (2.0 * std::sqrt(m2 + (l - mzp) * (l - mzp)) + b);
    if (std::isfinite(l)) return sg * l;
  }
  const double cg = std::abs(CT_guess), sg = CT_guess < 0.0 ? -1.0 : 1.0;
  return sg * glauert_start(0.5 * cg, m2, sg * mz);
}

/// The coupled problem without the nested Glauert iteration, where momentum_inflow is
/// Glauert's branch alone (no descent blend): Newton's method, safeguarded by bisection, on
/// F(l) = momentum_thrust(l) - thrust(l), which is increasing there (momentum_thrust is
/// monotone on the branch, the blade-element thrust decreases with the inflow). The
/// root is accepted only if it lies on the branch that momentum_inflow selects: the
/// blend is off at its C_T and l has the sign of C_T. Returns false otherwise (the
/// caller then solves the nested problem). On success lam is the root and dF = F'(lam).
/// ct_glauert: set to the root's C_T when it is refused only because the vortex-ring model
/// applies there (a start for the nested iteration, whose root is close). evaluations: if
/// given, incremented per evaluation of F. need_slope: false if dF is not wanted, which lets
/// the iteration end on a converged Newton step without evaluating F there
/// (SafeguardedNewton::converged_step).
template <class ThrustValues>
bool solve_inflow_direct(const ThrustValues& thrust_values, double m2, double mz, double l_start, double& lam,
                         double& dF, double* ct_glauert = nullptr, int* evaluations = nullptr, bool need_slope = true) {
  using A = AutoDiff<1>;
  const double eps = 4.0 * std::numeric_limits<double>::epsilon();
  double cm = 0.0;  // momentum_thrust at the last l given to F
  auto F = [&](double l, double& d) {
    if (evaluations) ++*evaluations;
    double dm = 0.0;
    cm = momentum_thrust(l, m2, mz, dm);
    const A tb = thrust_values(A(l, Eigen::Matrix<double, 1, 1>::Ones()));
    d = dm - tb.derivatives()(0);
    return cm - tb.value();
  };
  double l = l_start, d = 0.0, r = 0.0;
  SafeguardedNewton newton(1e-2);
  bool converged = false;
  for (int it = 0; it < kMaxIterations; ++it) {
    r = F(l, d);
    if (!std::isfinite(r) || !std::isfinite(d)) return false;
    if (std::abs(r) <= eps * std::max(std::abs(cm), kThrustFloor)) {
      converged = true;
      break;
    }
    const double next = newton.next(l, r, d);
    if (!need_slope && d > 0.0 && newton.converged_step(next, eps, kInflowFloor)) {
      double unused = 0.0;
      l = next;
      cm = momentum_thrust(l, m2, mz, unused);
      converged = true;
      break;
    }
    if (newton.done(next, l, eps, kInflowFloor)) {
      l = next;
      r = F(l, d);
      converged = std::isfinite(r) && std::isfinite(d);
      break;
    }
    l = next;
  }
  if (!converged || !(d > 0.0)) return false;
  const double ct = cm;
  // On momentum_inflow's branch: l has the sign of C_T, and Glauert's root alone applies.
  if (!(l * ct > 0.0)) return false;
  const double mzp = ct > 0.0 ? mz : -mz;
  if (vortex_ring_applies(m2, mzp, std::abs(ct) / 2.0)) {
    if (ct_glauert) *ct_glauert = ct;
    return false;
  }
  lam = l;
  dF = d;
  return true;
}
}  // namespace inflow_detail

/// What solve_inflow did: the evaluations of the direct iteration's residual and of the
/// nested iteration's (each one momentum_inflow with its slope, inflow_detail::Slope; 0 if
/// not needed).
struct SolveInflowStats {
  int direct = 0, nested = 0;
};

/// The coupled momentum / blade-element problem: find CT with CT = CT_bem(lambda0(CT)).
/// thrust(lambda0) gives the blade-element thrust coefficient; it must be a generic
/// callable accepting AutoDiff<1> (on the plain values of its other inputs) and S (on
/// the S inputs): pass two callables, thrust_values and thrust_s. Returns (CT, lambda0).
/// Solved to convergence by Newton's method with bracketing; SolverError on failure.
/// stats: if given, the numbers of evaluations of each iteration (SolveInflowStats).
template <class S, class ThrustValues, class ThrustS>
std::pair<S, S> solve_inflow(const ThrustValues& thrust_values, const ThrustS& thrust_s, const S& mu2, const S& mu_z,
                             double CT_guess, const char* who, SolveInflowStats* stats = nullptr) {
  using A = AutoDiff<1>;
  // Returning Eigen expression types from the callables would dangle: demand plain scalars.
  static_assert(std::is_same_v<std::decay_t<decltype(thrust_values(std::declval<A>()))>, A>,
                "thrust_values must return AutoDiff<1> for an AutoDiff<1> argument (declare the return type)");
  static_assert(std::is_same_v<std::decay_t<decltype(thrust_s(std::declval<S>()))>, S>,
                "thrust_s must return S (declare the return type)");
  const double m2 = value_of(mu2), mz = value_of(mu_z);
  double ct_start = CT_guess;  // the nested iteration's start (the direct root's C_T if refused)
  // Wherever the inflow is Glauert's branch alone, solve for lambda0 directly: momentum
  // theory's thrust is explicit in lambda0, so there is no inner Glauert iteration.
  {
    // The bracketed Newton iteration converges from any start; a close one saves
    // iterations (5.3 -> 3.4 on average over hover, climb and forward flight).
    const double l_start = inflow_detail::direct_start(thrust_values, m2, mz, CT_guess);
    double lam = 0.0, dF = 0.0;
    if (inflow_detail::solve_inflow_direct(thrust_values, m2, mz, l_start, lam, dF, &ct_start,
                                           stats ? &stats->direct : nullptr, !std::is_same_v<S, double>)) {
      if constexpr (std::is_same_v<S, double>) {
        (void)thrust_s;
        double slope = 0.0;
        return {inflow_detail::momentum_thrust(lam, m2, mz, slope), lam};
      } else {
        // One Newton step in the AD type from the converged root: exact first derivatives
        // (implicit function theorem); C_T follows from momentum theory at that lambda0.
        const S l0(lam);
        const S res = inflow_detail::momentum_thrust<S>(l0, mu2, mu_z) - thrust_s(l0);
        const S ls = l0 - res / S(dF);
        return {inflow_detail::momentum_thrust<S>(ls, mu2, mu_z), ls};
      }
    }
  }
  // Otherwise (in descent, where the axial model is blended in) iterate on s with
  // CT = 2 s sqrt(s^2 + mu^2 + mu_z^2) (inflow_detail::thrust_of_s): s is about the inflow
  // (exactly so in hover), the residual h(s) is smooth through CT = 0 both in still air
  // (where lambda0 = sqrt(CT/2) has an infinite slope in CT) and in moving air (where CT = s|s|
  // would make a zero-thrust root double and Newton's method linear), and it is increasing:
  // momentum_inflow increases with CT and the blade-element thrust decreases with the inflow,
  // so the root is unique and a bracket exists (h -> +-inf as s -> +-inf). Started from the
  // C_T of Glauert's root where the direct iteration found one (the vortex-ring model moves
  // it by a few per cent); the Glauert roots inside momentum_inflow start warm from their
  // values at the previous iterate.
  const double v2 = m2 + mz * mz;
  inflow_detail::InflowWarmStarts warm;
  double lam_last = 0.0, lam_slope = 0.0;  // momentum_inflow at the last iterate, d/ds of it
  auto h = [&](double sv, double& dh) {
    if (stats) ++stats->nested;
    double dc = 0.0;
    const double cv = inflow_detail::thrust_of_s(sv, v2, dc);
    // The inflow and its slope in s in plain doubles (inflow_detail::Slope).
    using D = inflow_detail::Slope;
    const D lam = momentum_inflow<D>(D(cv, dc), D(m2), D(mz), &warm);
    lam_last = lam.v;
    lam_slope = lam.d;
    const A r = A(cv, Eigen::Matrix<double, 1, 1>::Constant(dc)) -
                thrust_values(A(lam.v, Eigen::Matrix<double, 1, 1>::Constant(lam.d)));
    dh = r.derivatives()(0);
    return r.value();
  };
  double sv = inflow_detail::s_of_thrust(ct_start, v2), dh = 0.0, r = 0.0, dc = 0.0;
  inflow_detail::BasicSafeguardedNewton<true> newton(1e-2);
  const double eps = 4.0 * std::numeric_limits<double>::epsilon();
  bool converged = false;
  int it = 0;
  for (; it < inflow_detail::kMaxIterations; ++it) {
    r = h(sv, dh);
    if (!std::isfinite(r)) inflow_detail::fail(who, inflow_detail::thrust_of_s(sv, v2, dc), r, it);
    if (std::abs(r) <= eps * std::max(std::abs(inflow_detail::thrust_of_s(sv, v2, dc)), inflow_detail::kThrustFloor)) {
      converged = true;
      break;
    }
    const double next = newton.next(sv, r, dh);
    if constexpr (std::is_same_v<S, double>) {
      // A converged Newton step is taken without evaluating h there: s and C_T at the step,
      // lambda0 to first order along it (an error of the same order). (Not for AD scalars,
      // whose final step needs the slope at the root.)
      if (newton.converged_step(next, eps, inflow_detail::kInflowFloor))
        return {inflow_detail::thrust_of_s(next, v2, dc), lam_last + lam_slope * (next - sv)};
    }
    if (newton.done(next, sv, eps, inflow_detail::kInflowFloor)) {
      sv = next;
      r = h(sv, dh);
      converged = std::isfinite(r);
      break;
    }
    sv = next;
  }
  if (!converged) inflow_detail::fail(who, inflow_detail::thrust_of_s(sv, v2, dc), r, it);
  const double ct = inflow_detail::thrust_of_s(sv, v2, dc);
  if constexpr (std::is_same_v<S, double>) {
    (void)thrust_s;
    return {ct, lam_last};
  } else {
    // One Newton step in the AD type from the converged s: exact first derivatives. The
    // residual is that of C_T (the AD inputs enter through thrust_s and momentum_inflow),
    // dh = dR/dCT * dCT/ds, so C_T(s) is taken with constant coefficients.
    const S c0(ct);
    const S res = c0 - thrust_s(momentum_inflow<S>(c0, mu2, mu_z, &warm));
    const S ss = S(sv) - res / S(dh);
    using std::sqrt;
    const S cts = S(2.0) * ss * sqrt(ss * ss + S(v2));
    return {cts, momentum_inflow<S>(cts, mu2, mu_z, &warm)};
  }
}

}  // namespace simmodheli

#include "simmodheli/components/vortex_ring.hpp"
