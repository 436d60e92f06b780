#pragma once
// Drivetrain, engine and governor for a variable rotor speed (docs/rotor_speed.md).
//
// One rigid drivetrain: main rotor, tail rotor (geared n_tr) and engine (geared n_es)
// turn together at the main rotor speed Omega relative to the fuselage, Omega' of the
// state. Lagrange's equations of fuselage and rotor (kinetic energy
// 1/2 w.I w + 1/2 I_eff Omega^2 - s I_c r Omega, with I the whole helicopter's inertia,
// I_eff = I_mr + n_tr^2 I_tr + n_es^2 I_e the inertia reflected to the main shaft (without
// the engine's for the freewheeling rotor),
// I_c = I_mr the main rotor's polar inertia, s = mr_rotation: the rotor's absolute spin
// is Omega - s r) give
//   I_eff Omega' - s I_c r' = Q_Omega = Q_e - Q_mr - n_tr Q_tr
//   I w' - s I_c Omega' e_z = n - w x I w   (e_z: the shaft axis, tilted or not)
// with Q_mr, Q_tr the aerodynamic torques of the rotors (the main rotor's reaction s Q_mr
// is in n already) and Q_e the engine torque at the main shaft. The rotor's gyroscopic
// moments about x and y are carried by the flapping equations, as in the constant-speed
// model; the engine's and tail rotor's spin coupling with the body rates is neglected
// (n_es I_e and n_tr I_tr are a few per cent of I_mr).
//
// Engine: a glow two-stroke of the X-Cell 60 class, power linear in the throttle
// (Gavrilets, Mettler & Feron, AIAA 2001) times the full-throttle power curve of a
// spark/glow-ignition piston engine, P/P_max = x + x^2 - x^3 with x = omega_e/omega_peak
// (the cubic of Genta, Motor Vehicle Dynamics, 1997), at the main shaft Q_e = P/Omega.
// A one-way bearing (freewheel) keeps Q_e >= 0: the engine drives, it never brakes.
// Governor: PI on the head-speed error e = Omega_c - Omega, as RC governors are,
// throttle = sat(Kp e + Ki xi) on [0, 1], anti-windup by back-calculation
// xi' = e + (throttle - (Kp e + Ki xi)) / (Ki T_t) (Astrom & Hagglund, Advanced PID
// Control, 2006).
#include <cmath>
#include <stdexcept>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/smooth.hpp"
#include "simmodheli/model/parameters.hpp"

namespace simmodheli {

/// How the rotor speed is modelled.
enum class RotorSpeedModel {
  Constant,  ///< Omega = mr_omega (the paper's model): no drivetrain state
  Governed,  ///< states omega, governor_integral: the governor holds mr_omega
  Throttle,  ///< state omega, a fifth input throttle in [0, 1]: the engine without governor
  Free,      ///< state omega: engine disengaged (freewheel), the rotor driven by the air
};

/// Throttle band of the governor's saturation (C1 rounding of the limits 0 and 1).
inline constexpr double kThrottleBand = 0.02;

class Drivetrain {
 public:
  /// engine_coupled: false for the freewheeling rotor (rotor_speed = Free), whose one-way
  /// bearing leaves the engine's inertia out of the drivetrain (the tail stays driven).
  explicit Drivetrain(const HelicopterParameters& p, bool engine_coupled = true)
      : p_(p),
        sense_(p.mr_rotation >= 0 ? 1.0 : -1.0),
        i_eff_(p.mr_polar_inertia + p.tr_gear_ratio * p.tr_gear_ratio * p.tr_polar_inertia +
               (engine_coupled ? p.engine_gear_ratio * p.engine_gear_ratio * p.engine_inertia : 0.0)),
        i_c_(p.mr_polar_inertia),
        q_ref_(p.engine_max_power * p.engine_gear_ratio / p.engine_peak_speed) {}

  /// I_eff: the drivetrain's inertia reflected to the main rotor shaft [kg m^2].
  double effective_inertia() const { return i_eff_; }
  /// I_c: the inertia coupling the rotor speed with the body yaw rate [kg m^2].
  double coupling_inertia() const { return i_c_; }
  /// Full-throttle engine torque at the main shaft at Omega -> 0, P_max n_es / omega_peak [N m].
  double reference_torque() const { return q_ref_; }

  /// Engine torque at the main rotor shaft [N m] at the throttle (0..1) and the rotor
  /// speed omega [rad/s]: throttle P_max (x + x^2 - x^3) / Omega with x = n_es Omega /
  /// omega_peak, i.e. throttle Q_ref (1 + x - x^2); the freewheel makes it >= 0 (C1).
  template <class S>
  S engine_torque(const S& throttle, const S& omega) const {
    const S x = omega * S(p_.engine_gear_ratio / p_.engine_peak_speed);
    const S q = throttle * S(q_ref_) * (S(1.0) + x - x * x);
    return smooth_positive<S>(q, 1e-3 * q_ref_);
  }

  /// The governor's throttle (saturated on [0, 1]) from the speed error and its integral xi;
  /// xi_dot: the integrator's derivative with back-calculation anti-windup.
  template <class S>
  S governor(const S& omega, const S& xi, S& xi_dot) const {
    const S e = S(p_.mr_omega) - omega;
    const S raw = S(p_.governor_kp) * e + S(p_.governor_ki) * xi;
    const S thr = smooth_clip<S>(raw, 0.0, 1.0, kThrottleBand);
    xi_dot = e + (thr - raw) / S(p_.governor_ki * p_.governor_tracking_time);
    return thr;
  }

  /// Body angular acceleration and rotor-speed acceleration from the rigid body's
  /// w' = I^-1 (n - w x I w) (wdot, corrected in place) and the torque balance Q_Omega,
  /// by the equations above with e_z the shaft axis e (body axes; e_z for an untilted
  /// shaft), by Sherman-Morrison on I' = I - (I_c^2/I_eff) e e^T; g = I^-1 e.
  template <class S>
  S accelerations(const Eigen::Vector3d& e, const Eigen::Vector3d& g, Eigen::Matrix<S, 3, 1>& wdot,
                  const S& q_omega) const {
    const double c = i_c_ * i_c_ / i_eff_, k = sense_ * i_c_ / i_eff_;
    const S corr = (S(c) * wdot.dot(e.cast<S>()) + S(k) * q_omega) / S(1.0 - c * e.dot(g));
    wdot += g.cast<S>() * corr;
    return (q_omega + S(sense_ * i_c_) * wdot.dot(e.cast<S>())) / S(i_eff_);
  }

  /// Throws std::invalid_argument if the fuselage without the spinning rotor would have
  /// no positive inertia about the shaft axis e (I_c^2/I_eff e.I^-1 e must be < 1).
  void check(double inverse_inertia_ee) const {
    if (!(i_c_ * i_c_ / i_eff_ * inverse_inertia_ee < 1.0))
      throw std::invalid_argument(
          "HelicopterParameters: mr_polar_inertia = " + std::to_string(p_.mr_polar_inertia) +
          " is invalid: the main rotor's polar inertia must be smaller than the helicopter's yaw "
          "inertia (Izz) for a variable rotor speed");
  }

 private:
  HelicopterParameters p_;
  double sense_, i_eff_, i_c_, q_ref_;
};

}  // namespace simmodheli
