#pragma once
// Main rotor: blade pitch (eq. 3), momentum/blade-element inflow with a Pitt-Peters wake
// skew first harmonic, flapping dynamic (eq. 4, six states) or quasi-steady (eq. 5), hub
// loads (eqs. 11-12) from the closed forms of detail/main_rotor_closed_form.hpp, and their
// transfer to the centre of mass. Everything is computed in hub (shaft) axes, never in
// wind axes, so the model and its exact Jacobian are smooth through hover.
//
// Sense of rotation: the closed forms are for a rotor turning anticlockwise seen from
// above. A clockwise rotor is its mirror image in the body x-z plane: its inputs are
// mirrored (y components of velocities, roll and yaw rates), computed as an anticlockwise
// rotor, and the loads mirrored back (Y force, roll and yaw moments). Flapping states and
// cyclic inputs are defined relative to the sense of rotation (azimuth from the tail in
// the direction of rotation), so they need no mirroring.
//
// Shaft tilt (shaft_tilt.hpp): the hub axes are the body axes rotated by the shaft's forward
// and lateral tilt; the hub velocity and the rates are taken into hub axes before mirroring
// and the loads rotated back to body axes after it.
#include <Eigen/Dense>
#include <cmath>
#include <type_traits>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/detail/main_rotor_closed_form.hpp"
#include "simmodheli/components/inflow.hpp"
#include "simmodheli/components/loads.hpp"
#include "simmodheli/components/shaft_tilt.hpp"
#include "simmodheli/components/smooth.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

/// Pitt & Peters (1981) first-harmonic wake-skew factor 15 pi / 32: in wind axes
/// lambda1c = (15 pi / 32) tan(chi / 2) lambda0, chi the wake skew angle.
inline constexpr double kPittPetersFactor = 15.0 * M_PI / 32.0;

enum class FlappingModel { Dynamic, QuasiSteady };

template <class S>
struct MainRotorInput {
  // Normalised hub velocity (mirrored to an anticlockwise rotor), hub axes.
  S mu_x, mu_y, mu_z, pbar, qbar;
  S theta0, theta1c, theta1s;  // blade pitch (eq. 3)
  S beta0, beta1c, beta1s;     // flapping (dynamic model only)
  S dbeta0, dbeta1c, dbeta1s;  // flapping rates / Omega (dynamic model only)
  S rho;
  // The rotor speed and what follows from it (constants for the constant-speed model).
  S omega, tip_speed, area_tip2, lambda_beta2;
  S ground = S(0.0);  // ground effect (R / 4 h)^2 (Cheeseman & Bennett), 0 out of ground effect
};

/// Cheeseman & Bennett's ground effect (ARC R&M 3021, 1955): at the same induced power the
/// thrust in ground effect is T_OGE / (1 - g_e), g_e = g lambda^2 / (lambda^2 + mu^2) their
/// forward-flight form, g = (R / 4h)^2. With momentum theory's v ~ sqrt(T) (P = T v ~ T^3/2)
/// that is, at the same thrust, lambda_IGE = lambda (1 - g_e)^(3/2), lambda the inflow out of
/// ground effect (the derivation is in docs/ground.md).
template <class T>
T ground_effect_inflow(const T& lambda, const T& mu2, const T& g) {
  using std::sqrt;
  const T l2 = lambda * lambda;
  T f = T(1.0) - g;  // in hover (and with no flow at all) the full g
  if (value_of(l2) + value_of(mu2) > 0.0) f = T(1.0) - g * l2 / (l2 + mu2);
  return lambda * f * sqrt(f);
}

template <class S>
struct MainRotorOutput {
  S CT = S(0.0), CQ = S(0.0), CX = S(0.0), CY = S(0.0);
  S lambda0 = S(0.0), lambda1c = S(0.0), lambda1s = S(0.0);
  Eigen::Matrix<S, 3, 1> beta = Eigen::Matrix<S, 3, 1>::Zero();        ///< the flapping used
  Eigen::Matrix<S, 3, 1> beta_accel = Eigen::Matrix<S, 3, 1>::Zero();  ///< d2beta/dt2 (dynamic)
  Loads<S> loads;                                                      ///< at the centre of mass, body axes
  S torque = S(0.0);                                                   ///< shaft torque required [N m]
  S induced_velocity = S(0.0);                                         ///< lambda0 Omega R [m/s], positive down
};

/// The flap matrices at an input and, for the quasi-steady flapping, K's inverse: none of
/// them depends on the inflow, so an evaluation takes them once (in doubles) for its loads.
template <class S>
struct FlapSolve {
  closed_form::FlapMatrices<S> fm;
  Eigen::Matrix<S, 3, 3> k_inv = Eigen::Matrix<S, 3, 3>::Zero();  ///< quasi-steady flapping only
};

class MainRotor {
 public:
  MainRotor(const HelicopterParameters& p, FlappingModel flapping, bool ground_effect = false)
      : p_(p), flapping_(flapping), ground_effect_(ground_effect) {
    sense_ = p.mr_rotation >= 0 ? 1.0 : -1.0;
    area_ = M_PI * p.mr_radius * p.mr_radius;
    tip_speed_ = p.mr_omega * p.mr_radius;
    sigma_ = p.mr_blades * p.mr_chord / (M_PI * p.mr_radius);
    lambda_beta2_ = 1.0 + p.mr_hinge_stiffness / (p.mr_flap_inertia * p.mr_omega * p.mr_omega);
    hub_ = Eigen::Vector3d(p.mr_hub_x, p.mr_hub_y, p.mr_hub_z);
    lock_per_density_ = p.mr_chord * p.mr_lift_slope * std::pow(p.mr_radius, 4) / p.mr_flap_inertia;
    tilted_ = p.mr_shaft_tilt_lon != 0.0 || p.mr_shaft_tilt_lat != 0.0;
    hub_to_body_ = hub_to_body(p.mr_shaft_tilt_lon, p.mr_shaft_tilt_lat);
  }

  double sense() const { return sense_; }
  double tip_speed() const { return tip_speed_; }
  const Eigen::Vector3d& hub() const { return hub_; }
  /// Hub (shaft) axes to body axes (the identity for an untilted shaft).
  const Eigen::Matrix3d& hub_axes() const { return hub_to_body_; }
  FlappingModel flapping() const { return flapping_; }
  /// Lock number gamma = rho c a R^4 / I_beta at density rho.
  double lock_number(double rho) const { return rho * lock_per_density_; }

  /// Normalised, mirrored hub kinematics from the body velocity v and rates w (air-relative)
  /// at the constant rotor speed mr_omega.
  template <class S>
  void kinematics(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, MainRotorInput<S>& in) const {
    in.omega = S(p_.mr_omega);
    in.tip_speed = S(tip_speed_);
    in.area_tip2 = S(area_ * tip_speed_ * tip_speed_);
    in.lambda_beta2 = S(lambda_beta2_);
    hub_kinematics<S>(v, w, S(1.0 / tip_speed_), S(1.0 / p_.mr_omega), in);
  }

  /// The same at the rotor speed omega of the state (variable rotor speed): tip speed, the
  /// flap frequency lambda_beta^2 = 1 + k_beta / (I_beta Omega^2) and the normalisations follow it.
  template <class S>
  void kinematics(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, const S& omega,
                  MainRotorInput<S>& in) const {
    in.omega = omega;
    in.tip_speed = omega * S(p_.mr_radius);
    in.area_tip2 = S(area_) * in.tip_speed * in.tip_speed;
    const S inv_om = S(1.0) / omega;
    in.lambda_beta2 = S(1.0) + S(p_.mr_hinge_stiffness / p_.mr_flap_inertia) * inv_om * inv_om;
    hub_kinematics<S>(v, w, inv_om * S(1.0 / p_.mr_radius), inv_om, in);
  }

  /// Ground effect on: the coefficient (R / 4h)^2 at the hub's height h above the ground,
  /// with h held (C1) above 0.35 R, where Cheeseman & Bennett's image solution (singular at
  /// h = R/4) is no longer meaningful; a skid-equipped model stands at h ~ 0.5-0.7 R.
  template <class S>
  S ground_coefficient(const S& height) const {
    const double h_min = kGroundEffectMinHeight * p_.mr_radius;
    const S h = S(h_min) + smooth_ramp<S>(height - S(h_min), 0.05 * p_.mr_radius);
    const S r = S(0.25 * p_.mr_radius) / h;
    return r * r;
  }
  bool ground_effect() const { return ground_effect_; }
  /// The hub's height below which the ground-effect coefficient is held, in rotor radii.
  static constexpr double kGroundEffectMinHeight = 0.35;

  /// Pitt-Peters first harmonic in hub axes: the inflow grows towards the downstream edge
  /// of the disc, lambda(r, psi) = lambda0 (1 + k r e_r . d), d the in-plane direction of
  /// the flow; k = (15 pi/32) tan(chi/2), tan(chi/2) = mu / (V + |lambda|), V the speed
  /// through the disc: no division by mu, smooth in hover.
  template <class T>
  static void wake_skew(const T& lambda0, const T& mu_x, const T& mu_y, const T& mu_z, T& l1c, T& l1s) {
    const T k = T(kPittPetersFactor) * wake_skew_ratio<T>(lambda0, mu_x * mu_x + mu_y * mu_y, mu_z);
    l1c = k * mu_x;
    l1s = -k * mu_y;
  }

  /// wake_skew's k / (15 pi/32) = lambda0 / (V + |lambda0 - mu_z|), V = sqrt(mu2 +
  /// (lambda0 - mu_z)^2), with mu2 = mu_x^2 + mu_y^2; 0 where the denominator vanishes (no
  /// flow through or along the disc). With `slope` (plain doubles: the inflow iteration's
  /// thrust), its derivative in lambda0 too, (1 - k dden/dlambda0) / den (tested against AD:
  /// Inflow.WakeSkewRatioSlopeMatchesAutoDiff).
  template <class T>
  static T wake_skew_ratio(const T& lambda0, const T& mu2, const T& mu_z, double* slope = nullptr) {
    using std::abs;
    using std::sqrt;
    const T lam = lambda0 - mu_z;
    const T V = sqrt(mu2 + lam * lam);
    const T den = V + abs(lam);
    if (value_of(den) == 0.0) {
      if (slope) *slope = 0.0;
      return T(0.0);
    }
    const T k = lambda0 / den;
    if (slope) {
      const double lv = value_of(lam), Vv = value_of(V);
      const double dden = (Vv > 0.0 ? lv / Vv : 0.0) + (lv > 0.0 ? 1.0 : lv < 0.0 ? -1.0 : 0.0);
      *slope = (1.0 - value_of(k) * dden) / value_of(den);
    }
    return k;
  }

  /// Everything at a given uniform inflow lambda0: wake skew, flapping (eq. 5 when
  /// quasi-steady, the states' eq. (4) accelerations when dynamic) and hub loads.
  /// (l1c, l1s given: those first harmonics instead of the wake skew's.)
  template <class T>
  MainRotorOutput<T> at_inflow(const MainRotorInput<T>& in, const T& lambda0, const T* l1c = nullptr,
                               const T* l1s = nullptr, const FlapSolve<T>* flap = nullptr) const {
    MainRotorOutput<T> out;
    out.lambda0 = lambda0;
    if (l1c && l1s) {
      out.lambda1c = *l1c;
      out.lambda1s = *l1s;
    } else {
      wake_skew<T>(lambda0, in.mu_x, in.mu_y, in.mu_z, out.lambda1c, out.lambda1s);
    }
    FlapSolve<T> own;
    if (!flap) {
      own = flap_solve<T>(in);
      flap = &own;
    }
    const closed_form::FlapMatrices<T>& fm = flap->fm;
    const Eigen::Matrix<T, 3, 1> f = forcing<T>(in, lambda0, out.lambda1c, out.lambda1s);
    Eigen::Matrix<T, 3, 1> dbeta;
    if (flapping_ == FlappingModel::QuasiSteady) {
      out.beta = flap->k_inv * f;  // eq. (5)
      dbeta.setZero();
    } else {
      out.beta << in.beta0, in.beta1c, in.beta1s;
      dbeta << in.dbeta0, in.dbeta1c, in.dbeta1s;
      // eq. (4): beta'' = forcing - C beta' - K beta, with ' = d/dpsi.
      out.beta_accel = (f - fm.C * dbeta - fm.K * out.beta) * (in.omega * in.omega);
    }
    const closed_form::HubLoadCoefficients<T> c =
        closed_form::hub_loads_hub<T>(hub_input<T>(in, lambda0, out.lambda1c, out.lambda1s, out.beta, dbeta));
    out.CT = c.CT;
    out.CQ = c.CQ;
    out.CX = c.CX;
    out.CY = c.CY;
    return out;
  }

  /// The blade-element thrust coefficient alone at the inflow lambda0 and its wake skew
  /// (the inflow iteration's function, for AD scalars): no flapping matrices unless the
  /// flapping is quasi-steady.
  template <class T>
  T thrust_coefficient(const MainRotorInput<T>& in, const T& lambda0) const {
    T l1c, l1s;
    wake_skew<T>(lambda0, in.mu_x, in.mu_y, in.mu_z, l1c, l1s);
    return thrust_at<T>(in, lambda0, l1c, l1s);
  }

  /// The blade-element thrust coefficient at the inflow (lambda0, lambda1c, lambda1s).
  template <class T>
  T thrust_at(const MainRotorInput<T>& in, const T& lambda0, const T& l1c, const T& l1s) const {
    Eigen::Matrix<T, 3, 1> beta, dbeta;
    if (flapping_ == FlappingModel::QuasiSteady) {
      const closed_form::FlapMatrices<T> fm = flap_matrices<T>(in);
      beta = fm.K.inverse() * forcing<T>(in, lambda0, l1c, l1s);
      dbeta.setZero();
    } else {
      beta << in.beta0, in.beta1c, in.beta1s;
      dbeta << in.dbeta0, in.dbeta1c, in.dbeta1s;
    }
    return closed_form::thrust_coefficient_hub<T>(hub_input<T>(in, lambda0, l1c, l1s, beta, dbeta));
  }

  /// The blade-element thrust at the plain values of `in` as an affine function of the
  /// inflow: C_T = c0 + c1 lambda0 + c2 lambda1c + c3 lambda1s. Blade-element theory with
  /// a linear lift curve is linear in the normal velocity U_P, hence in the inflow (tested:
  /// Inflow.MainRotorThrustIsAffineInTheInflow), and in hub axes C_T does not depend on the
  /// flapping beta, only on its rates (zero with the quasi-steady flapping), so eq. (5) does
  /// not enter: the generated c0 and slopes, in doubles, once per evaluation, leave the
  /// inflow iteration only the wake skew's few operations.
  template <class S>
  Eigen::Vector4d thrust_inflow_coefficients(const MainRotorInput<S>& in) const {
    MainRotorInput<double> values;
    if constexpr (!std::is_same_v<S, double>) cast_values(in, values);
    const MainRotorInput<double>& dv = [&]() -> const MainRotorInput<double>& {
      if constexpr (std::is_same_v<S, double>)
        return in;  // no copy for doubles
      else
        return values;
    }();
    Eigen::Vector3d beta = Eigen::Vector3d::Zero(), dbeta = Eigen::Vector3d::Zero();
    if (flapping_ != FlappingModel::QuasiSteady) {
      beta << dv.beta0, dv.beta1c, dv.beta1s;
      dbeta << dv.dbeta0, dv.dbeta1c, dv.dbeta1s;
    }
    return closed_form::thrust_inflow_coefficients_hub<double>(hub_input<double>(dv, 0.0, 0.0, 0.0, beta, dbeta));
  }

  /// Full evaluation: inflow solved to convergence, flapping, loads at the centre of mass.
  template <class S>
  MainRotorOutput<S> evaluate(const MainRotorInput<S>& in) const {
    using A = AutoDiff<1>;
    // In doubles the flap matrices (and K^-1) for the loads, once.
    constexpr bool plain = std::is_same_v<S, double>;
    const FlapSolve<double> flap = [&] {
      if constexpr (plain)
        return flap_solve<double>(in);
      else
        return FlapSolve<double>{};
    }();
    // The iteration's thrust on the plain values, in doubles with its slope: the affine form
    // of thrust_inflow_coefficients with wake_skew's lambda1c = P k mu_x, lambda1s = -P k mu_y
    // (k = wake_skew_ratio): c0 + c1 lambda0 + K k with K = P (c2 mu_x - c3 mu_y). The AD
    // path's final Newton step calls wake_skew itself, through thrust_s.
    const Eigen::Vector4d c = thrust_inflow_coefficients(in);
    const double mxv = value_of(in.mu_x), myv = value_of(in.mu_y), mzv = value_of(in.mu_z);
    const double m2v = mxv * mxv + myv * myv, K = kPittPetersFactor * (c[2] * mxv - c[3] * myv);
    auto thrust_values = [&](const A& l) -> A {
      double dk = 0.0;
      const double k = wake_skew_ratio<double>(l.value(), m2v, mzv, &dk);
      A t(c[0] + c[1] * l.value() + K * k);
      t.derivatives() = (c[1] + K * dk) * l.derivatives();
      return t;
    };
    auto thrust_s = [&](const S& l) -> S { return thrust_coefficient<S>(in, l); };
    // Start from the thrust of a typical hover (sigma a / 2 * 0.02); the bracketed Newton
    // iteration does not depend on it for convergence.
    const double ct_guess = 0.01 * sigma_ * p_.mr_lift_slope;
    const S mu2 = in.mu_x * in.mu_x + in.mu_y * in.mu_y;
    S lambda0;
    if (!ground_effect_) {
      lambda0 = solve_inflow<S>(thrust_values, thrust_s, mu2, in.mu_z, ct_guess, "main rotor inflow").second;
    } else {
      // In ground effect the iteration runs on the inflow out of ground effect l (momentum
      // theory unchanged); the blade element sees lambda_IGE(l).
      const A m2v(value_of(mu2)), gv(value_of(in.ground));
      auto ge_values = [&](const A& l) -> A { return thrust_values(ground_effect_inflow<A>(l, m2v, gv)); };
      auto ge_s = [&](const S& l) -> S {
        return thrust_coefficient<S>(in, ground_effect_inflow<S>(l, mu2, in.ground));
      };
      const S l_oge = solve_inflow<S>(ge_values, ge_s, mu2, in.mu_z, ct_guess, "main rotor inflow").second;
      lambda0 = ground_effect_inflow<S>(l_oge, mu2, in.ground);
    }
    MainRotorOutput<S> out = [&] {
      if constexpr (plain)
        return at_inflow<S>(in, lambda0, nullptr, nullptr, &flap);
      else
        return at_inflow<S>(in, lambda0);
    }();
    with_loads<S>(in, out);
    return out;
  }

  /// The same at a given inflow (the dynamic inflow's states, dynamic_inflow.hpp): the
  /// uniform lambda0 with the quasi-steady wake skew, or with the first harmonics given.
  template <class S>
  MainRotorOutput<S> at_state_inflow(const MainRotorInput<S>& in, const S& lambda0) const {
    MainRotorOutput<S> out = at_inflow<S>(in, lambda0);
    with_loads<S>(in, out);
    return out;
  }
  template <class S>
  MainRotorOutput<S> at_state_inflow(const MainRotorInput<S>& in, const S& lambda0, const S& l1c, const S& l1s) const {
    MainRotorOutput<S> out = at_inflow<S>(in, lambda0, &l1c, &l1s);
    with_loads<S>(in, out);
    return out;
  }

 private:
  /// The hub loads of at_inflow's output, at the centre of mass in body axes (in place).
  template <class S>
  void with_loads(const MainRotorInput<S>& in, MainRotorOutput<S>& out) const {
    const S lambda0 = out.lambda0;
    const S q = in.rho * in.area_tip2;
    // Hub loads, mirrored frame: thrust along -z, in-plane forces; spring moments (eq. 12)
    // roll -(n/2) k_beta beta1s and pitch -(n/2) k_beta beta1c; the reaction of the shaft
    // torque on the fuselage +Q about z for an anticlockwise rotor.
    Eigen::Matrix<S, 3, 1> f(q * out.CX, q * out.CY, -q * out.CT);
    out.torque = q * S(p_.mr_radius) * out.CQ;
    const double half_n_k = 0.5 * p_.mr_blades * p_.mr_hinge_stiffness;
    Eigen::Matrix<S, 3, 1> m(-S(half_n_k) * out.beta[2], -S(half_n_k) * out.beta[1], out.torque);
    // Mirror back, then to body axes.
    f.y() *= S(sense_);
    m.x() *= S(sense_);
    m.z() *= S(sense_);
    if (tilted_) {
      f = hub_to_body_.cast<S>() * f;
      m = hub_to_body_.cast<S>() * m;
    }
    out.loads.force = f;
    out.loads.moment = m + hub_.cast<S>().cross(f);
    out.induced_velocity = lambda0 * in.tip_speed;
  }

  /// A body-axes vector in hub axes.
  template <class S>
  Eigen::Matrix<S, 3, 1> to_hub(const Eigen::Matrix<S, 3, 1>& b) const {
    if (!tilted_) return b;
    return hub_to_body_.transpose().cast<S>() * b;
  }

  template <class S>
  void hub_kinematics(const Eigen::Matrix<S, 3, 1>& v, const Eigen::Matrix<S, 3, 1>& w, const S& inv_vt,
                      const S& inv_om, MainRotorInput<S>& in) const {
    const Eigen::Matrix<S, 3, 1> vh = to_hub<S>(point_velocity<S>(v, w, hub_)), wh = to_hub<S>(w);
    in.mu_x = vh.x() * inv_vt;
    in.mu_y = S(sense_) * vh.y() * inv_vt;
    in.mu_z = vh.z() * inv_vt;
    in.pbar = S(sense_) * wh.x() * inv_om;
    in.qbar = wh.y() * inv_om;
  }

  template <class T>
  closed_form::FlapMatrices<T> flap_matrices(const MainRotorInput<T>& in) const {
    return closed_form::flap_matrices_hub<T>(in.mu_x, in.mu_y, in.rho * T(lock_per_density_), in.lambda_beta2);
  }
  template <class T>
  FlapSolve<T> flap_solve(const MainRotorInput<T>& in) const {
    FlapSolve<T> out;
    out.fm = flap_matrices<T>(in);
    if (flapping_ == FlappingModel::QuasiSteady) out.k_inv = out.fm.K.inverse();  // 3x3 cofactor inverse, AD-friendly
    return out;
  }

  /// (gamma/8) [B_theta theta + B_omega (pbar, qbar) + B_lambda lambda], eq. (4)'s right side
  /// (the generated expansion, without the matrices).
  template <class T>
  Eigen::Matrix<T, 3, 1> forcing(const MainRotorInput<T>& in, const T& lambda0, const T& l1c, const T& l1s) const {
    return closed_form::flap_forcing_hub<T>(in.mu_x, in.mu_y, in.rho * T(lock_per_density_), in.theta0, in.theta1c,
                                            in.theta1s, T(p_.mr_twist), in.pbar, in.qbar, in.mu_z, lambda0, l1c, l1s);
  }

  template <class T>
  closed_form::HubLoadInputHub<T> hub_input(const MainRotorInput<T>& in, const T& lambda0, const T& l1c, const T& l1s,
                                            const Eigen::Matrix<T, 3, 1>& beta,
                                            const Eigen::Matrix<T, 3, 1>& dbeta) const {
    closed_form::HubLoadInputHub<T> h;
    h.mu_x = in.mu_x;
    h.mu_y = in.mu_y;
    h.mu_z = in.mu_z;
    h.lambda0 = lambda0;
    h.lambda1c = l1c;
    h.lambda1s = l1s;
    h.pbar = in.pbar;
    h.qbar = in.qbar;
    h.theta0 = in.theta0;
    h.theta1c = in.theta1c;
    h.theta1s = in.theta1s;
    h.theta_tw = T(p_.mr_twist);
    h.beta0 = beta[0];
    h.beta1c = beta[1];
    h.beta1s = beta[2];
    h.dbeta0 = dbeta[0];
    h.dbeta1c = dbeta[1];
    h.dbeta1s = dbeta[2];
    h.sigma = T(sigma_);
    h.lift_slope = T(p_.mr_lift_slope);
    h.cd0 = T(p_.mr_profile_drag);
    return h;
  }

  /// The plain values of `in` in the scalar A (an AD scalar with zero derivatives, or double).
  template <class S, class A>
  static void cast_values(const MainRotorInput<S>& in, MainRotorInput<A>& out) {
    out.mu_x = A(value_of(in.mu_x));
    out.mu_y = A(value_of(in.mu_y));
    out.mu_z = A(value_of(in.mu_z));
    out.pbar = A(value_of(in.pbar));
    out.qbar = A(value_of(in.qbar));
    out.theta0 = A(value_of(in.theta0));
    out.theta1c = A(value_of(in.theta1c));
    out.theta1s = A(value_of(in.theta1s));
    out.beta0 = A(value_of(in.beta0));
    out.beta1c = A(value_of(in.beta1c));
    out.beta1s = A(value_of(in.beta1s));
    out.dbeta0 = A(value_of(in.dbeta0));
    out.dbeta1c = A(value_of(in.dbeta1c));
    out.dbeta1s = A(value_of(in.dbeta1s));
    out.rho = A(value_of(in.rho));
    out.lambda_beta2 = A(value_of(in.lambda_beta2));
    out.ground = A(value_of(in.ground));
  }

  HelicopterParameters p_;
  FlappingModel flapping_;
  bool ground_effect_ = false;
  double sense_, area_, tip_speed_, sigma_, lambda_beta2_, lock_per_density_;
  Eigen::Vector3d hub_;
  bool tilted_ = false;
  Eigen::Matrix3d hub_to_body_ = Eigen::Matrix3d::Identity();
};

}  // namespace simmodheli
