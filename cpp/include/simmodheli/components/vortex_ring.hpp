#pragma once
// The vortex-ring state of a rotor in descent: Johnson's model (W. Johnson, "Model for
// Vortex Ring State Influence on Rotorcraft Flight Dynamics", NASA TP-2005-213477, 2005),
// written as a smooth function of the velocities scaled by the hover induced velocity,
// X = V_z / v_h (climb positive) and Y = V_x / v_h (edgewise), for the induced velocity
// ratio f = v / v_h, with the total inflow g = X + f (docs/model.md sec. 6).
//
// Johnson defines the model by its stability boundary: at fixed collective the thrust
// falls with the descent rate (dT/dV_d < 0, lost heave damping) exactly where
// dg/dX < 0. In axial flow that is V_zX < X < V_zN (-1.5 .. -0.45), with the published
// values g = 0.85 at N and 1.25 at X; with edgewise speed the two ends move towards each
// other and meet at Y = V_xM = 0.95:
//   X_N(Y) = (V_zN + V_zX)/2 + (V_zN - V_zX)/2 (1 - (Y/V_xM)^2)^0.2,
//   X_X(Y) = (V_zN + V_zX)/2 - (V_zN - V_zX)/2 (1 - (Y/V_xM)^2)^1.5,
// and the region ends at E: X_E = V_zE + (X_X(Y) - V_zX), V_zE = -2; it starts at
// V_zD = -0.2. Between the points g is a cubic (Hermite) with g' = 0 at N and X, the value
// and slope of momentum theory at D and of the baseline (deep-descent) curve at E, so the
// model is C1 in X and Y. The node values are momentum theory's at (Y, X_N) and (Y, X_X)
// plus Johnson's axial increments (0.85 and 1.25 less momentum theory's g at V_zN, V_zX)
// scaled by his (1 - (Y/V_xM)^6)^(1/2). Where each number comes from (NASA TP-2005-213477,
// the model's algorithm and constants tables): V_zD, V_zN, g_N, V_zX, g_X, V_zE, V_xM, the
// boundary's exponents 0.2 and 1.5 and the shift of E with X_X, the zero slope of g at N and
// X, momentum theory's value and slope at D, the increments' (1 - (Y/V_xM)^6)^(1/2); kappa = 1
// (the induced velocity is momentum theory's: the blade element carries the losses) and
// f = 1 (Johnson's full vortex-ring increment). This library's: the baseline's slope at E
// besides its value (a C1 join), the deep-descent baseline (the axial curve of inflow.hpp), and
// the smoothing constants below (kNoseFloor, kFadeFrom, kDeepGlauertFrom, kGlauertFrom).
// Two choices of this library keep the model smooth where the published boundary closes
// (its nose at Y = V_xM, where X_N(Y) and the increments' factor have an infinite slope): the
// nodes use s = 1 - (Y/V_xM)^2 floored smoothly at kNoseFloor (they never meet), and the
// increments fade out over (Y/V_xM)^2 = kFadeFrom .. 1 (a quintic smoothstep times Johnson's
// factor), which closes the region of lost damping at Y = 0.92 instead of 0.95. From
// Y = V_xM on the curve is blended into Glauert's root (smoothstep in Y up to kGlauertFrom);
// beyond E (deep descent) the baseline is the axial curve (axial_inflow_ratio), blended into
// Glauert's root over kDeepGlauertFrom .. V_xM (where that root is unique: Y > (4/27)^(1/4)
// = 0.62). Outside X < V_zD, Y < kGlauertFrom the inflow is Glauert's root alone.
#include <cmath>
#include <type_traits>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/inflow.hpp"

namespace simmodheli {

namespace vortex_ring_detail {
// Johnson's parameters (NASA TP-2005-213477, the VRS model's table).
inline constexpr double kZD = -0.2, kZN = -0.45, kGN = 0.85, kZX = -1.5, kGX = 1.25, kZE = -2.0, kXM = 0.95;
// This library's choices: where the deep-descent baseline and then the whole model become
// Glauert's root (scaled edgewise speed).
inline constexpr double kDeepGlauertFrom = 0.70, kGlauertFrom = 1.25;
// The floor of s = 1 - (Y/V_xM)^2 in the node positions (also the width of its smooth
// corner) and the start of the increments' fade in (Y/V_xM)^2: this library's choices,
// which keep the boundary within 0.03 v_h of Johnson's up to Y = 0.9 and close it by 0.92.
inline constexpr double kNoseFloor = 0.03, kFadeFrom = 0.85;
inline constexpr double kZM = 0.5 * (kZN + kZX), kHalfWidth = 0.5 * (kZN - kZX);
// Johnson's axial increments: the published g at N and X less momentum theory's
// (normal working state, g = X/2 + sqrt(X^2/4 + 1)).
inline const double kDN = kGN - (kZN / 2 + std::sqrt(kZN * kZN / 4 + 1)),
                    kDX = kGX - (kZX / 2 + std::sqrt(kZX * kZX / 4 + 1));

/// Quintic smoothstep on t in [0, 1] (C2).
template <class S>
S quintic_step(const S& t) {
  return t * t * t * (S(10.0) + t * (S(6.0) * t - S(15.0)));
}

/// s^p for a fixed exponent p with one call of std::pow also for AD scalars (whose pow calls
/// it twice, for the value and the slope).
inline double pow_fixed(double s, double p) { return std::pow(s, p); }
template <class D>
Eigen::AutoDiffScalar<D> pow_fixed(const Eigen::AutoDiffScalar<D>& s, double p) {
  const double v = value_of(s), t = std::pow(v, p);
  Eigen::AutoDiffScalar<D> out(t);
  out.derivatives() = s.derivatives() * (p * t / v);
  return out;
}
inline inflow_detail::Slope pow_fixed(const inflow_detail::Slope& s, double p) {
  const double t = std::pow(s.v, p);
  return inflow_detail::Slope(t, s.d * (p * t / s.v));
}

/// Glauert's root in units of v_h: the largest f with f^2 (Y^2 + (X + f)^2) = 1, with its
/// slope df/dX; for AD scalars refined by one Newton step (exact first derivatives), for
/// inflow_detail::Slope with the implicit-function slope (inflow_detail::refined_root). warm:
/// a warm start, updated with the root (inflow_detail::GlauertWarmStart), or null.
template <class S>
S glauert_ratio(const S& Y2, const S& X, S* dfdX = nullptr, inflow_detail::GlauertWarmStart* warm = nullptr) {
  using std::sqrt;
  const double y2v = value_of(Y2), xv = value_of(X);
  const auto [f0, dG] = glauert_inflow(2.0, y2v, -xv, warm ? warm->start(y2v, xv) : 0.0);
  if (warm) warm->store(y2v, xv, f0);
  auto refined = [&] {
    const S g0 = S(f0) + X;
    return inflow_detail::refined_root<S>(f0, S(2.0 * f0) * sqrt(Y2 + g0 * g0) - S(2.0), std::max(dG, 1e-9));
  };
  S f(f0);
  if constexpr (std::is_same_v<S, inflow_detail::Slope>) {
    // The implicit-function slopes in Y^2 and X, which the warm start stores (none where
    // the slope is not finite: then from the residual).
    inflow_detail::GlauertWarmStart local;
    if (!warm) local.store(y2v, xv, f0);
    const inflow_detail::GlauertWarmStart& w = warm ? *warm : local;
    f = w.f > 0.0 ? S(f0, w.fY * Y2.d + w.fX * X.d) : refined();
  } else if constexpr (!std::is_same_v<S, double>) {
    f = refined();
  }
  if (dfdX) {
    const S g = X + f;
    *dfdX = -f * f * g / (f * (Y2 + g * g) + f * f * g);
  }
  return f;
}

/// Cubic Hermite through (x0, g0, s0) and (x1, g1, s1), at x.
template <class S>
S hermite(const S& x, const S& x0, const S& g0, const S& s0, const S& x1, const S& g1, const S& s1) {
  const S L = x1 - x0, t = (x - x0) / L, t2 = t * t, t3 = t2 * t;
  return g0 * (S(2.0) * t3 - S(3.0) * t2 + S(1.0)) + L * s0 * (t3 - S(2.0) * t2 + t) +
         g1 * (S(3.0) * t2 - S(2.0) * t3) + L * s1 * (t3 - t2);
}

/// The deep-descent baseline f and its slope df/dX at X (X <= -1.475 where it is used): the
/// axial curve, blended into Glauert's root in Y (warm: that root's warm start, or null).
template <class S>
S deep(const S& Y2, const S& X, S& dfdX, inflow_detail::GlauertWarmStart* warm = nullptr) {
  using std::sqrt;
  using namespace inflow_detail;
  const double y = std::sqrt(value_of(Y2));
  S fg(0.0), dg(0.0);  // (set below whenever used; -Wmaybe-uninitialized cannot see it at -O1)
  if (y > kDeepGlauertFrom) {
    fg = glauert_ratio<S>(Y2, X, &dg, warm);
    if (y >= kXM) {
      dfdX = dg;
      return fg;
    }
  }
  const S fa = axial_inflow_ratio<S>(X);
  // The axial curve's slope on its vortex-ring segment (-2 <= X <= 0, where X_E lies).
  const S dfa =
      S(kK1) + X * (S(2.0 * kK2) + X * (S(3.0 * kK3) + X * S(4.0 * kK4))) - (S(kShiftB) + S(2.0 * kShiftC) * X);
  if (!(y > kDeepGlauertFrom)) {
    dfdX = dfa;
    return fa;
  }
  const S c = quintic_step<S>((sqrt(Y2) - S(kDeepGlauertFrom)) / S(kXM - kDeepGlauertFrom));
  dfdX = (S(1.0) - c) * dfa + c * dg;
  return (S(1.0) - c) * fa + c * fg;
}
}  // namespace vortex_ring_detail

/// Whether the vortex-ring model applies at these ratios (mu_z > 0 positive down, mu2 =
/// mu^2, lh2 = lambda_h^2 = C_T/2 > 0): X < V_zD and Y < kGlauertFrom. Elsewhere the inflow
/// is Glauert's root alone.
inline bool vortex_ring_applies(double mu2, double mu_z, double lh2) {
  using namespace vortex_ring_detail;
  if (!(lh2 > 0.0) || !(mu_z > 0.0)) return false;
  return mu_z * mu_z > kZD * kZD * lh2 && mu2 < kGlauertFrom * kGlauertFrom * lh2;
}

/// Johnson's induced velocity ratio f = v / v_h at Y2 = (V_x / v_h)^2 and X = V_z / v_h
/// (vortex_ring_applies). Template on the scalar. Only the nodes that the point's segment
/// needs are evaluated, and Glauert's root at the point only where it is used (the
/// deep-descent baseline's blend, Y > kDeepGlauertFrom, and beyond the nose, Y > V_xM).
/// warm: warm starts of these Glauert roots (a sequence of nearby calls), or null.
template <class S>
S vortex_ring_ratio(const S& Y2, const S& X, inflow_detail::InflowWarmStarts* warm) {
  using std::sqrt;
  using namespace vortex_ring_detail;
  const double y2 = value_of(Y2) / (kXM * kXM), xv = value_of(X);
  // Johnson's boundary on s = 1 - (Y/V_xM)^2, floored smoothly at kNoseFloor (so the nodes
  // move at a bounded rate in Y near the boundary's nose, where s^0.2 has an infinite
  // slope); his increments scaled by (1 - (Y/V_xM)^6)^(1/2) and faded out over (Y/V_xM)^2 =
  // kFadeFrom .. 1. (Normalized to s = 1 in axial flow, where the nodes are Johnson's exactly.)
  const S s0 = S(1.0) - Y2 / S(kXM * kXM), sm = s0 - S(kNoseFloor);
  const double one = kNoseFloor + 0.5 * ((1.0 - kNoseFloor) + std::hypot(1.0 - kNoseFloor, kNoseFloor));
  const S s = (S(kNoseFloor) + S(0.5) * (sm + sqrt(sm * sm + S(kNoseFloor * kNoseFloor)))) / S(one);
  const S xN = S(kZM) + S(kHalfWidth) * pow_fixed(s, 0.2), xX = S(kZM) - S(kHalfWidth) * s * sqrt(s);
  const S xE = S(kZE) + (xX - S(kZX));
  S f;
  if (xv <= value_of(xE)) {
    // Deep descent: the baseline, which beyond the nose is Glauert's root itself (so the
    // blend below would return it unchanged).
    S unused;
    f = deep<S>(Y2, X, unused, warm ? &warm->point : nullptr);
    if (y2 > 1.0) return f;
  } else {
    // Johnson's scaling of the increments with edgewise speed, (1 - (V_x/V_xM)^6)^(1/2), times
    // this library's fade near the nose (C1 where his factor has an infinite slope, Y = V_xM).
    S a(1.0);
    if (y2 >= 1.0) {
      a = S(0.0);
    } else {
      a = sqrt(S(1.0) - Y2 * Y2 * Y2 / S(std::pow(kXM, 6)));
      if (y2 > kFadeFrom) a *= S(1.0) - quintic_step<S>((Y2 / S(kXM * kXM) - S(kFadeFrom)) / S(1.0 - kFadeFrom));
    }
    // The nodes: N and X momentum theory's g plus Johnson's increments.
    auto node_N = [&]() -> S { return xN + glauert_ratio<S>(Y2, xN, nullptr, warm ? &warm->N : nullptr) + a * S(kDN); };
    auto node_X = [&]() -> S { return xX + glauert_ratio<S>(Y2, xX, nullptr, warm ? &warm->X : nullptr) + a * S(kDX); };
    S g;
    if (xv >= value_of(xN)) {
      // Node D: momentum theory's value and slope.
      S dfD;
      const S fD = glauert_ratio<S>(Y2, S(kZD), &dfD, warm ? &warm->D : nullptr);
      g = hermite<S>(X, xN, node_N(), S(0.0), S(kZD), S(kZD) + fD, S(1.0) + dfD);
    } else if (xv >= value_of(xX)) {
      g = hermite<S>(X, xX, node_X(), S(0.0), xN, node_N(), S(0.0));
    } else {
      S dfE;
      const S fE = deep<S>(Y2, xE, dfE, warm ? &warm->E : nullptr);
      g = hermite<S>(X, xE, xE + fE, S(1.0) + dfE, xX, node_X(), S(0.0));
    }
    f = g - X;
  }
  if (!(y2 > 1.0)) return f;
  const S fG = glauert_ratio<S>(Y2, X, nullptr, warm ? &warm->point : nullptr);
  const S b = quintic_step<S>((sqrt(Y2) - S(kXM)) / S(kGlauertFrom - kXM));
  return (S(1.0) - b) * f + b * fG;
}

}  // namespace simmodheli
