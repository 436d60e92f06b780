#pragma once
// Drivetrain, engine and governor for a variable rotor speed (docs/rotor_speed.md).
//
// Main rotor and tail rotor (geared n_tr) turn together at the main rotor speed Omega
// relative to the fuselage, Omega' of the state; the engine (geared n_es) turns with them
// at n_es Omega in the constant-speed model (its gyroscopic option), has its own speed
// behind the one-way clutch with an engine (below) and is left out of the freewheeling
// rotor (Free). With I the whole helicopter's inertia (every spinning part's inertia
// included, as if locked), I_eff = I_mr + n_tr^2 I_tr the inertia reflected to the main
// shaft and c = h / Omega the angular momentum of the parts turning with Omega relative to
// the fuselage per unit Omega (body axes: -s I_mr e for the main rotor, s = mr_rotation, e
// the shaft axis; n_tr I_tr a_tr for the tail rotor about its rotation vector a_tr; at
// constant speed +s n_es I_e e for the engine, which turns the other way, kEngineSense),
// the kinetic energy is 1/2 w.I w + 1/2 I_eff Omega^2 + Omega c.w and Lagrange's equations
// of fuselage and rotor are (Free)
//   I_eff Omega' + c.w' = Q_Omega = -Q_mr - n_tr Q_tr
//   I w' + c Omega' = n - w x I w - Omega w x c_rigid
// with Q_mr, Q_tr the aerodynamic torques of the rotors (the main rotor's reaction s Q_mr
// is in n already). The last term is the gyroscopic moment of the rigidly spinning parts
// (tail rotor, and the engine at constant speed: c_rigid = c + s I_mr e);
// the main rotor's, w x (-s I_mr e), lies in the hub plane and is carried by the flapping
// (and bar) equations, as in the constant-speed model (docs/rotor_speed.md §2).
//
// With an engine (rotor_speed Governed, Throttle) the engine is a body of its own behind a
// one-way clutch, turning at the engine speed omega_e (a state), its angular momentum
// omega_e c_e with c_e = -s kEngineSense I_e e:
//   I_eff Omega' + c.w' = n_es Q_c - Q_mr - n_tr Q_tr
//   I_e omega_e' + c_e.w' = Q_e - Q_c
//   I w' + c Omega' + c_e omega_e' = n - w x I w - w x (Omega c_rigid + omega_e c_e)
// with Q_c >= 0 the clutch torque at the engine shaft (the overrunning rotor takes none).
//
// Engine: a glow two-stroke of the X-Cell 60 class, power linear in the throttle
// (Gavrilets, Mettler & Feron, AIAA 2001) times the full-throttle (brake) power curve of a
// spark/glow-ignition piston engine, P/P_max = x + x^2 - x^3 with x = omega_e/omega_peak
// (the cubic of Genta, Motor Vehicle Dynamics, 1997), at the engine shaft Q_b = P/omega_e.
// The brake curve nets out the running engine's friction; at a closed throttle the engine
// drags: Q_e = throttle Q_b - (1 - smoothstep(throttle / kEngineDragThrottle)) Q_f, with
// Q_f = Q_f0 sgn(omega_e) + b_f omega_e its closed-throttle friction and pumping torque,
// Coulomb + viscous (sgn rounded over kEngineFrictionBand); above kEngineDragThrottle the
// published map holds unchanged.
// One-way clutch: the unilateral constraint omega_e <= n_es Omega with Q_c >= 0 and
// Q_c (n_es Omega - omega_e) = 0 (complementarity; Pfeiffer & Glocker, Multibody Dynamics
// with Unilateral Contacts, 1996), regularised by a penalty on the slip speed (the velocity
// regularisation of a set-valued law, Karnopp, ASME JDSMC 107, 1985):
// Q_c = k max(omega_e - n_es Omega, 0), C1-rounded over kClutchSlipBand, k = I_e / tau_c.
// Governor: PI on the head-speed error e = Omega_c - Omega, as RC governors are,
// throttle = sat(Kp e + Ki xi) on [0, 1], anti-windup by back-calculation
// xi' = e + (throttle - (Kp e + Ki xi)) / (Ki T_t) (Astrom & Hagglund, Advanced PID
// Control, 2006).
#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/smooth.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

/// How the rotor speed is modelled.
enum class RotorSpeedModel {
  Constant,  ///< Omega = mr_omega (the paper's model): no drivetrain state
  Governed,  ///< states omega, engine_speed, governor_integral: the governor holds mr_omega
  Throttle,  ///< states omega, engine_speed, a fifth input throttle in [0, 1]: no governor
  Free,      ///< state omega: engine disengaged for good, the rotor driven by the air
};

/// The engine's sense of rotation relative to the main rotor: -1, one external spur-gear
/// mesh (the pinion on the engine's clutch bell drives the main gear), as on the X-Cell and
/// X-Treme class of RC helicopters.
inline constexpr double kEngineSense = -1.0;

/// Throttle band of the governor's saturation (C1 rounding of the limits 0 and 1).
inline constexpr double kThrottleBand = 0.02;
/// Slip-speed band of the clutch's rounded max [rad/s at the engine]: well below the
/// engaged slip Q_c / k (about 5 rad/s in hover, 0.3 % of the engine speed).
inline constexpr double kClutchSlipBand = 0.5;
/// Engine-speed band of the Coulomb friction's rounded sign [rad/s]: 100 rpm.
inline constexpr double kEngineFrictionBand = 10.0;
/// The throttle's idle band: the closed-throttle drag fades out (C1) between throttle 0 and
/// this; above it the engine's net torque is the published brake map throttle Q_b.
inline constexpr double kEngineDragThrottle = 0.1;

class Drivetrain {
 public:
  /// e: the shaft axis, a_tr: the tail rotor's rotation vector (body axes), inertia_inverse:
  /// I^-1 of the whole helicopter; the coupling with the body (c, g = I^-1 c, c_e, g_e and the
  /// accelerations' matrix) follows from them and the parameters, once. The defaults: an
  /// untilted shaft and tail rotor and a fuselage held fixed (I^-1 = 0).
  explicit Drivetrain(const HelicopterParameters& p, RotorSpeedModel model = RotorSpeedModel::Constant,
                      const Eigen::Vector3d& e = Eigen::Vector3d::UnitZ(),
                      const Eigen::Vector3d& a_tr = Eigen::Vector3d::UnitY(),
                      const Eigen::Matrix3d& inertia_inverse = Eigen::Matrix3d::Zero())
      : p_(p),
        sense_(p.mr_rotation >= 0 ? 1.0 : -1.0),
        engine_state_(model == RotorSpeedModel::Governed || model == RotorSpeedModel::Throttle),
        i_eff_(p.mr_polar_inertia + p.tr_gear_ratio * p.tr_gear_ratio * p.tr_polar_inertia),
        i_c_(p.mr_polar_inertia),
        i_engine_(model == RotorSpeedModel::Constant ? p.engine_gear_ratio * p.engine_inertia : 0.0),
        q_ref_(p.engine_max_power / p.engine_peak_speed),
        k_clutch_(p.engine_inertia / p.clutch_time_constant) {
    c_ = spin_momentum(e, a_tr, true);
    c_rigid_ = spin_momentum(e, a_tr, false);
    g_ = inertia_inverse * c_;
    c_e_ = engine_spin_momentum(e);
    g_e_ = inertia_inverse * c_e_;
    a_ = i_eff_ - c_.dot(g_);
    b_ = -c_.dot(g_e_);
    d_ = p_.engine_inertia - c_e_.dot(g_e_);
    inv_det_ = 1.0 / (a_ * d_ - b_ * b_);
  }

  /// Whether the engine has its own speed state behind the clutch (Governed, Throttle).
  bool engine_state() const { return engine_state_; }
  /// I_eff: the inertia of the parts turning with the main rotor, reflected to its shaft
  /// (main and tail rotor; the engine is behind its clutch) [kg m^2].
  double effective_inertia() const { return i_eff_; }
  /// I_c: the inertia coupling the rotor speed with the body yaw rate [kg m^2].
  double coupling_inertia() const { return i_c_; }
  /// c = h / Omega [kg m^2]: the angular momentum of the parts turning with Omega relative
  /// to the fuselage per unit main rotor speed, body axes, from the shaft axis e and the
  /// tail rotor's rotation vector a_tr (and the engine's at constant speed);
  /// with_main_rotor false: the rigidly spinning parts alone, whose gyroscopic moment
  /// -Omega w x c the body equations carry.
  Eigen::Vector3d spin_momentum(const Eigen::Vector3d& e, const Eigen::Vector3d& a_tr, bool with_main_rotor) const {
    Eigen::Vector3d c = -sense_ * kEngineSense * i_engine_ * e + p_.tr_gear_ratio * p_.tr_polar_inertia * a_tr;
    if (with_main_rotor) c -= sense_ * i_c_ * e;
    return c;
  }
  /// c_e = h_e / omega_e [kg m^2]: the engine's angular momentum per unit engine speed
  /// (an engine state), body axes: it turns against the main rotor (kEngineSense).
  Eigen::Vector3d engine_spin_momentum(const Eigen::Vector3d& e) const {
    return -sense_ * kEngineSense * p_.engine_inertia * e;
  }
  /// c = spin_momentum(e, a_tr, true), c_rigid = spin_momentum(e, a_tr, false) and c_e =
  /// engine_spin_momentum(e) at the construction's axes.
  const Eigen::Vector3d& spin_total() const { return c_; }
  const Eigen::Vector3d& spin_rigid() const { return c_rigid_; }
  const Eigen::Vector3d& spin_engine() const { return c_e_; }
  /// Full-throttle engine torque at omega_e -> 0, P_max / omega_peak [N m at the engine].
  double reference_torque() const { return q_ref_; }
  /// k = I_e / tau_c: the clutch torque per unit slip speed [N m s/rad at the engine].
  double clutch_gain() const { return k_clutch_; }

  /// The engine's friction torque Q_f0 sgn(omega_e) + b_f omega_e [N m at the engine].
  template <class S>
  S engine_friction(const S& omega_e) const {
    const S sgn = smooth_clip<S>(omega_e * S(1.0 / kEngineFrictionBand), -1.0, 1.0, 0.25);
    return S(p_.engine_friction_torque) * sgn + S(p_.engine_friction_viscous) * omega_e;
  }
  /// The engine's net torque at its shaft [N m] at the throttle (0..1) and the engine
  /// speed omega_e [rad/s]: throttle Q_b - (1 - smoothstep(throttle / kEngineDragThrottle)) Q_f,
  /// Q_b = Q_ref (1 + x - x^2) the full-throttle torque P_max (x + x^2 - x^3) / omega_e,
  /// x = omega_e / omega_peak.
  template <class S>
  S engine_torque(const S& throttle, const S& omega_e) const {
    const S x = omega_e * S(1.0 / p_.engine_peak_speed);
    const S q_full = S(q_ref_) * (S(1.0) + x - x * x);
    const S drag = S(1.0) - smoothstep<S>(throttle * S(1.0 / kEngineDragThrottle));
    return throttle * q_full - drag * engine_friction<S>(omega_e);
  }
  /// The one-way clutch's torque at the engine shaft [N m]: k max(omega_e - n_es Omega, 0)
  /// rounded over kClutchSlipBand: the engine drives the rotor, an overrunning rotor is free.
  template <class S>
  S clutch_torque(const S& omega_e, const S& omega) const {
    return S(k_clutch_) * smooth_ramp<S>(omega_e - S(p_.engine_gear_ratio) * omega, kClutchSlipBand);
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
  /// w'_0 = I^-1 (n - w x I w - gyroscopic moment) (wdot, corrected in place) and the torque
  /// balance Q_Omega, by the equations above with c = spin_total() and g = I^-1 c:
  /// Omega' = (Q_Omega - c.w'_0) / (I_eff - c.g), w' = w'_0 - g Omega'.
  template <class S>
  S accelerations(Eigen::Matrix<S, 3, 1>& wdot, const S& q_omega) const {
    const S omega_dot = (q_omega - wdot.dot(c_.cast<S>())) / S(a_);
    wdot -= g_.cast<S>() * omega_dot;
    return omega_dot;
  }
  /// The same with the engine behind its clutch (c_e = spin_engine(), g_e = I^-1 c_e,
  /// q_engine = Q_e - Q_c): the 2 x 2 system (its matrix taken at construction)
  ///   (I_eff - c.g) Omega' - (c.g_e) omega_e' = Q_Omega - c.w'_0
  ///   -(c_e.g) Omega' + (I_e - c_e.g_e) omega_e' = q_engine - c_e.w'_0
  /// then w' = w'_0 - g Omega' - g_e omega_e'. Returns Omega', engine_dot = omega_e'.
  template <class S>
  S accelerations(Eigen::Matrix<S, 3, 1>& wdot, const S& q_omega, const S& q_engine, S& engine_dot) const {
    const S r1 = q_omega - wdot.dot(c_.cast<S>()), r2 = q_engine - wdot.dot(c_e_.cast<S>());
    const S omega_dot = (S(d_) * r1 - S(b_) * r2) * S(inv_det_);
    engine_dot = (S(a_) * r2 - S(b_) * r1) * S(inv_det_);
    wdot -= g_.cast<S>() * omega_dot + g_e_.cast<S>() * engine_dot;
    return omega_dot;
  }

  /// Throws std::invalid_argument if the fuselage without the spinning rotor would have
  /// no positive inertia about the shaft axis (c.I^-1 c / I_eff must be < 1; c, g as in
  /// accelerations), or if an engine behind its clutch has no inertia.
  void check() const {
    if (!(c_.dot(g_) < i_eff_))
      throw std::invalid_argument(
          "HelicopterParameters: mr_polar_inertia = " + std::to_string(p_.mr_polar_inertia) +
          " is invalid: the main rotor's polar inertia must be smaller than the helicopter's yaw "
          "inertia (Izz) for a variable rotor speed");
    if (engine_state_ && !(p_.engine_inertia > 0.0))
      throw std::invalid_argument("HelicopterParameters: engine_inertia = " + std::to_string(p_.engine_inertia) +
                                  " is invalid: the engine behind the one-way clutch (rotor_speed governed or "
                                  "throttle) needs a positive inertia");
  }

 private:
  HelicopterParameters p_;
  double sense_;
  bool engine_state_;
  double i_eff_, i_c_, i_engine_, q_ref_, k_clutch_;
  // The coupling with the body: c, c_rigid, g = I^-1 c, c_e, g_e = I^-1 c_e, and the
  // accelerations' matrix [[a, b], [b, d]] with 1 / its determinant.
  Eigen::Vector3d c_, c_rigid_, g_, c_e_, g_e_;
  double a_ = 0.0, b_ = 0.0, d_ = 0.0, inv_det_ = 0.0;
};

}  // namespace simmodheli
