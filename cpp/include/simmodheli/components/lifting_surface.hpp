#pragma once
// Normal-force coefficient of a small lifting surface (tailplane, fin) over the whole
// range of incidence: linear lift slope up to the stall angle, then a quarter sine wave to
// the flat-plate normal-force coefficient at 90 deg (Hoerner, Fluid-Dynamic Lift, ch. 4:
// C_N ~ 1.2 for a low-aspect-ratio flat plate normal to the flow). Continuous in alpha, and
// smooth at 90 deg (a surface in a vertical wash, e.g. in hover, sits there).
#include <cmath>

#include "simmodheli/autodiff.hpp"

namespace simmodheli {

inline constexpr double kFlatPlateNormalForce = 1.2;

template <class S>
S normal_force_coefficient(const S& alpha, double lift_slope, double stall_angle) {
  using std::abs;
  const double a = value_of(alpha);
  if (std::abs(a) <= stall_angle) return S(lift_slope) * alpha;
  const double cn_stall = lift_slope * stall_angle;
  const double sign = a > 0 ? 1.0 : -1.0;
  using std::sin;
  const S phase = (abs(alpha) - S(stall_angle)) * S((M_PI / 2) / (M_PI / 2 - stall_angle));
  return S(sign) * (S(cn_stall) + S(kFlatPlateNormalForce - cn_stall) * sin(phase));
}

/// Normal force [N] on a surface of area S_ref whose normal is along the axis n of the
/// flow plane (n, t): un = airflow component along n (positive: flow towards +n, the
/// relative wind pushing the surface towards +n), ut = component along the chord.
/// Incidence alpha = atan2(un, |ut|) + incidence. Returns the force along +n.
template <class S>
S surface_normal_force(const S& un, const S& ut, double rho_area_half, double incidence, double lift_slope,
                       double stall_angle) {
  using std::abs;
  using std::atan2;
  const S q2 = un * un + ut * ut;
  // At zero airspeed the force and its derivatives vanish (it is quadratic in speed);
  // atan2(0, 0) must not be differentiated.
  if (value_of(q2) < 1e-24) return S(0.0);
  const S alpha = atan2_ad(S(un), S(abs(ut))) + S(incidence);
  return S(rho_area_half) * q2 * normal_force_coefficient(alpha, lift_slope, stall_angle);
}

}  // namespace simmodheli
