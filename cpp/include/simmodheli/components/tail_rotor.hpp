#pragma once
// Tail rotor: thrust and torque from the momentum / blade-element inflow iteration of
// the main rotor, without flapping (Padfield 2007, sec. 3.2.3). Its shaft is the body y
// axis canted by tr_cant about body x (shaft_tilt.hpp; positive: the thrust tilts up);
// the thrust points to starboard for an anticlockwise main rotor (it balances the
// main rotor torque with a negative yaw moment), to port for a clockwise one. Uniform
// inflow, blade element with linear twist, averaged over azimuth:
//   CT = (sigma a / 2) [theta0 (1/3 + mu^2/2) + theta_tw (1/4 + mu^2/4) + (mu_z - lambda0)/2]
//   CQ = (sigma/2) [cd0 (1 + mu^2)/4 - a (mu_z - lambda0)(theta0/3 + theta_tw/4) - a (mu_z - lambda0)^2/2]
#include <Eigen/Core>
#include <cmath>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/inflow.hpp"
#include "simmodheli/components/loads.hpp"
#include "simmodheli/components/shaft_tilt.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

template <class S>
struct TailRotorOutput {
  S CT = S(0.0), CQ = S(0.0), lambda0 = S(0.0), thrust = S(0.0), torque = S(0.0);
  S induced_velocity = S(0.0);  ///< [m/s], the wash flows opposite to the thrust
  Loads<S> loads;
};

class TailRotor {
 public:
  explicit TailRotor(const HelicopterParameters& p) : p_(p) {
    omega_ = p.mr_omega * p.tr_gear_ratio;
    tip_speed_ = omega_ * p.tr_radius;
    area_ = M_PI * p.tr_radius * p.tr_radius;
    sigma_ = p.tr_blades * p.tr_chord / (M_PI * p.tr_radius);
    const double side = p.mr_rotation >= 0 ? 1.0 : -1.0;
    axis_ = tail_rotor_axis(side, p.tr_cant);
    pos_ = Eigen::Vector3d(p.tr_x, p.tr_y, p.tr_z);
    // The rotation vector: along the thrust for the anticlockwise main rotor; a pseudovector,
    // so the mirror image keeps its y component and flips its z one (see evaluate).
    spin_axis_ = Eigen::Vector3d(0.0, std::cos(p.tr_cant), -side * std::sin(p.tr_cant));
  }
  const Eigen::Vector3d& thrust_axis() const { return axis_; }
  double omega() const { return omega_; }
  /// The rotation vector's direction in body axes (the sense of the tail rotor's spin).
  const Eigen::Vector3d& spin_axis() const { return spin_axis_; }

  template <class T>
  T thrust_coefficient(const T& theta0, const T& mu2, const T& mu_z, const T& lambda0) const {
    return T(sigma_ * p_.tr_lift_slope / 2.0) * (theta0 * (T(1.0 / 3.0) + mu2 / T(2.0)) +
                                                 T(p_.tr_twist) * (T(0.25) + mu2 / T(4.0)) + (mu_z - lambda0) / T(2.0));
  }

  /// main_rotor_speed: the main rotor speed of the state (variable rotor speed; the tail
  /// rotor turns at tr_gear_ratio times it), or null for the constant mr_omega.
  template <class S>
  TailRotorOutput<S> evaluate(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, const S& theta0t,
                              const S& rho, const S* main_rotor_speed = nullptr) const {
    using A = AutoDiff<1>;
    const Eigen::Matrix<S, 3, 1> vt = point_velocity<S>(v, w, pos_);
    const S va = vt.dot(axis_.cast<S>());
    S tip = S(tip_speed_), inv = S(1.0 / tip_speed_);
    if (main_rotor_speed) {
      tip = *main_rotor_speed * S(p_.tr_gear_ratio * p_.tr_radius);
      inv = S(1.0) / tip;
    }
    const S mu_z = -va * inv;  // positive when the flow comes from the thrust side
    const S mu2 = (vt.squaredNorm() - va * va) * inv * inv;
    // The thrust is affine in the inflow (thrust_coefficient): its value at 0 and its slope
    // -sigma a / 4, once, make each iterate two operations.
    const double t0 = thrust_coefficient<double>(value_of(theta0t), value_of(mu2), value_of(mu_z), 0.0);
    const double t1 = -sigma_ * p_.tr_lift_slope / 4.0;
    auto thrust_values = [&](const A& l) -> A {
      A t(t0 + t1 * l.value());
      t.derivatives() = t1 * l.derivatives();
      return t;
    };
    auto thrust_s = [&](const S& l) -> S { return thrust_coefficient<S>(theta0t, mu2, mu_z, l); };
    const auto [CT, lambda0] = solve_inflow<S>(thrust_values, thrust_s, mu2, mu_z, 0.005, "tail rotor inflow");
    TailRotorOutput<S> out;
    out.CT = CT;
    out.lambda0 = lambda0;
    const S lp = mu_z - lambda0;
    out.CQ = S(sigma_ / 2.0) * (S(p_.tr_profile_drag) * (S(1.0) + mu2) / S(4.0) -
                                S(p_.tr_lift_slope) * lp * (theta0t / S(3.0) + S(p_.tr_twist / 4.0)) -
                                S(p_.tr_lift_slope) * lp * lp / S(2.0));
    S q = rho * S(area_ * tip_speed_ * tip_speed_);
    if (main_rotor_speed) q = rho * S(area_) * tip * tip;
    out.thrust = q * CT;
    out.torque = q * S(p_.tr_radius) * out.CQ;
    out.induced_velocity = lambda0 * tip;
    const Eigen::Matrix<S, 3, 1> f = axis_.cast<S>() * out.thrust;
    out.loads = Loads<S>::at_point(f, pos_);
    // Shaft torque reaction about the rotation vector. Taken along the thrust for the
    // anticlockwise main rotor (+y without cant). A rotation vector is a pseudo-vector, so
    // the mirror image of the helicopter (clockwise main rotor) keeps its y component while
    // the thrust turns to port.
    out.loads.moment -= spin_axis_.cast<S>() * out.torque;
    return out;
  }

 private:
  HelicopterParameters p_;
  double omega_, tip_speed_, area_, sigma_;
  Eigen::Vector3d axis_, pos_, spin_axis_;
};

}  // namespace simmodheli
