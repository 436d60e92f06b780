#pragma once
// Pitt-Peters dynamic inflow (Pitt & Peters, Vertica 5, 1981; Peters & HaQuang, JAHS 33(4),
// 1988): the main rotor's induced inflow lambda = lambda0 + r (lambda1c cos psi + lambda1s sin
// psi) as states, driven by the rotor's aerodynamic thrust and first-harmonic (roll, pitch)
// loading through the apparent-mass matrix M and the wake-skew L-matrix of the literature:
//   M dlambda/dtau + L^-1 lambda = (C_T, l_c, l_s),   tau = Omega t,
//   M = diag(8/(3 pi), 16/(45 pi), 16/(45 pi)),
//   L (wind axes, x downstream) = [[1/(2 V_T), -q X/V, 0], [q X/V_T, 2 (1 - X^2)/V, 0],
//                                  [0, 0, 2 (1 + X^2)/V]],
// (l_c, l_s) = -(C_M, C_L) the pitch and roll loading (positive where it loads the disc's
// psi = 0 and 90 deg sides), V_T = sqrt(mu^2 + lambda^2) the flow, V = (mu^2 + lambda (lambda +
// lambda0)) / V_T Peters' mass-flow parameter (lambda = lambda0 - mu_z the flow through the disc),
// X = tan(chi/2) the wake skew, q = 15 pi/64. Two generalisations make the quasi-steady limit
// today's inflow exactly (docs/dynamic_inflow.md derives both): the uniform row's momentum
// term 2 V_T lambda0 is the thrust at which the quasi-steady model (momentum_inflow, with its
// descent blend) gives lambda0, and the harmonic rows relax to the quasi-steady wake skew
// (MainRotor::wake_skew) plus the loading's share; in Glauert's normal working state out of
// ground effect both are the literature's equations. Ground effect acts on the disc:
// the state lambda0 is the wake's inflow out of ground effect, the disc sees
// ground_effect_inflow(lambda0) (Cheeseman & Bennett's image, instantaneous).
// Variants (InflowModel): the uniform state alone with the quasi-steady wake skew
// (dynamic_uniform: the quasi-steady limit is today's model exactly), or all three states
// (pitt_peters: the first harmonics also follow the aerodynamic roll and pitch moments, new
// physics for a hingeless rotor, whose trim moments are the spring's).
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/inflow.hpp"
#include "simmodheli/components/main_rotor.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"

namespace simmodheli {

enum class InflowModel { QuasiSteady, DynamicUniform, PittPeters };

namespace pitt_peters {
/// Apparent masses: the uniform component's 8/(3 pi) (the impermeable disc's, Tuckerman;
/// Peters & HaQuang 1988) and the first harmonics' 16/(45 pi).
inline constexpr double kMassUniform = 8.0 / (3.0 * M_PI);
inline constexpr double kMassHarmonic = 16.0 / (45.0 * M_PI);
/// The L-matrix's skew coupling L13 / tan(chi/2) = 15 pi / 64 (twice it is the wake-skew
/// factor kPittPetersFactor of the quasi-steady first harmonic).
inline constexpr double kSkewCoupling = 15.0 * M_PI / 64.0;
/// Peters' mass-flow parameter V of the harmonic rows is held positive: below half the flow
/// V_T (only in descent through the vortex ring, where momentum theory has no mass flow)
/// it is V_T/2 exp(2 V / V_T - 1), C1 at V = V_T/2.
inline constexpr double kMassFlowFloor = 0.5;
}  // namespace pitt_peters

/// The thrust coefficient T_qs at which the quasi-steady inflow momentum_inflow(T, mu^2, mu_z)
/// is lambda (its inverse: momentum_inflow increases with the thrust): Glauert's
/// 2 lambda sqrt(mu^2 + (lambda - mu_z)^2) where that is momentum_inflow's branch, else the
/// root by the safeguarded Newton iteration; for AD scalars one Newton step in the AD type
/// (exact derivatives, implicit function theorem). SolverError if the iteration fails.
template <class S>
S quasi_steady_thrust(const S& lambda, const S& mu2, const S& mu_z) {
  using namespace inflow_detail;
  const double l = value_of(lambda), m2 = value_of(mu2), mz = value_of(mu_z);
  double slope = 0.0;
  const double c0 = momentum_thrust(l, m2, mz, slope);
  if (std::abs(momentum_inflow<double>(c0, m2, mz) - l) <= 1e-12 * std::max(std::abs(l), kInflowFloor))
    return momentum_thrust<S>(lambda, mu2, mu_z);  // Glauert's branch: explicit
  const double eps = 4.0 * std::numeric_limits<double>::epsilon();
  SafeguardedNewton newton(std::max(std::abs(c0), kThrustFloor));
  double c = c0, r = 0.0, d = 0.0;
  bool converged = false;
  int it = 0;
  for (; it < kMaxIterations; ++it) {
    // The residual and its slope in plain doubles (Slope: the double model's values).
    const Slope g = momentum_inflow<Slope>(Slope(c, 1.0), Slope(m2), Slope(mz));
    r = g.v - l;
    d = g.d;
    if (std::abs(r) <= eps * std::max(std::abs(l), kInflowFloor)) {
      converged = true;
      break;
    }
    const double next = newton.next(c, r, d);
    if (newton.done(next, c, eps, kThrustFloor)) {
      c = next;
      converged = true;
      break;
    }
    c = next;
  }
  if (!converged || !std::isfinite(c)) fail("dynamic inflow: the quasi-steady thrust", c, r, it);
  if constexpr (std::is_same_v<S, double>) {
    return c;
  } else {
    if (!(d > 0.0 && std::isfinite(d))) return S(c);  // an infinite slope of the inflow: no sensitivity
    return S(c) - (momentum_inflow<S>(S(c), mu2, mu_z) - lambda) / S(d);
  }
}

/// The dynamic inflow of the main rotor (InflowModel), stateless: the disc's inflow from the
/// states and their rates. The states (lambda0, lambda1c, lambda1s) are in the rotor's hub
/// axes and mirrored frame (MainRotorInput: an anticlockwise rotor, harmonics about the hub
/// azimuth from the tail in the direction of rotation), normalised by the blade speed Omega R.
class DynamicInflow {
 public:
  DynamicInflow(const HelicopterParameters& p, InflowModel model) : model_(model) {
    // kappa gamma = sigma a / 2: the aerodynamic flap moment harmonics (per I_beta Omega^2) to
    // the rotor's roll and pitch loading coefficients.
    sigma_a_half_ = 0.5 * p.mr_blades * p.mr_chord / (M_PI * p.mr_radius) * p.mr_lift_slope;
    lock_per_density_ = p.mr_chord * p.mr_lift_slope * std::pow(p.mr_radius, 4) / p.mr_flap_inertia;
  }
  InflowModel model() const { return model_; }
  /// 0, 1 or 3 states.
  static constexpr int count(InflowModel m) {
    return m == InflowModel::PittPeters ? 3 : m == InflowModel::DynamicUniform ? 1 : 0;
  }
  bool harmonics() const { return model_ == InflowModel::PittPeters; }

  /// The rotor at the states x (count(model) of them): the disc's uniform inflow (the ground
  /// effect on the wake's lambda0 when in.ground > 0), the harmonics from the states
  /// (pitt_peters) or the quasi-steady wake skew (dynamic_uniform).
  template <class S>
  MainRotorOutput<S> rotor(const MainRotor& mr, const MainRotorInput<S>& in, const S* x) const {
    const S l0 = disc_inflow<S>(mr, in, x[0]);
    return harmonics() ? mr.at_state_inflow<S>(in, l0, x[1], x[2]) : mr.at_state_inflow<S>(in, l0);
  }

  /// dx/dt of the states x at the rotor output `out` (rotor()) and its input `in`: eq. in the
  /// file comment, in time t (d/dtau = d/dt / Omega). The caller adds -x Omega'/Omega for a
  /// varying blade speed (the states are normalised by it).
  template <class S>
  void derivatives(const MainRotorInput<S>& in, const MainRotorOutput<S>& out, const S* x, S* xdot) const {
    using std::abs;
    using std::exp;
    using std::sqrt;
    using namespace pitt_peters;
    const S mu2 = in.mu_x * in.mu_x + in.mu_y * in.mu_y;
    const S lam = x[0] - in.mu_z;  // the flow through the disc, positive down
    const S VT = sqrt(mu2 + lam * lam);
    const S den = VT + abs(lam);  // tan(chi/2) = mu / den
    const S thrust_balance = out.CT - quasi_steady_thrust<S>(x[0], mu2, in.mu_z);
    if (!harmonics()) {
      xdot[0] = in.omega * thrust_balance / S(kMassUniform);
      return;
    }
    // The quasi-steady wake skew of the disc's inflow (today's first harmonic) and the
    // aerodynamic roll and pitch loading (l_c, l_s) = (sigma a / 2 gamma) (a1c, a1s).
    S s1c, s1s;
    MainRotor::wake_skew<S>(out.lambda0, in.mu_x, in.mu_y, in.mu_z, s1c, s1s);
    const Eigen::Matrix<S, 2, 1> h(x[1] - s1c, x[2] - s1s);
    const Eigen::Matrix<S, 2, 1> a = aero_flap_moments<S>(in, out);
    const S kappa = S(sigma_a_half_) / (in.rho * S(lock_per_density_));
    const Eigen::Matrix<S, 2, 1> load = kappa * a;
    // Wind-axes matrices in hub axes without dividing by mu: with t = tan(chi/2),
    // m = (mu_x, -mu_y) (the skew's direction, t e_c = m / den), det = 1 - (1 - q^2) t^2 and
    // Peters' V = (mu^2 + lam (lam + lambda0)) / V_T (held positive, kMassFlowFloor):
    // D = ds I + (dc - ds) e_c e_c^T, dc = V / (2 det), ds = V / (2 (1 + t^2)).
    const S zero = S(0.0) * x[0];
    S t2 = zero, inv_den = zero, V = zero;
    if (value_of(den) > 0.0) {
      inv_den = S(1.0) / den;
      t2 = mu2 * inv_den * inv_den;
      const S Vp = (mu2 + lam * (lam + x[0])) / VT;
      const double floor = kMassFlowFloor * value_of(VT);
      V = value_of(Vp) >= floor ? Vp : S(kMassFlowFloor) * VT * exp(Vp / (S(kMassFlowFloor) * VT) - S(1.0));
    }
    const double q2 = kSkewCoupling * kSkewCoupling;
    const S det = S(1.0) - S(1.0 - q2) * t2;
    const S ds = V / (S(2.0) * (S(1.0) + t2));
    // (dc - ds) / mu^2 = (V / 2) (2 - q^2) / (den^2 det (1 + t^2)), smooth at mu = 0.
    const S g = V * S(0.5 * (2.0 - q2)) * inv_den * inv_den / (det * (S(1.0) + t2));
    const Eigen::Matrix<S, 2, 1> m(in.mu_x, -in.mu_y);
    const S mh = m.dot(h);
    const Eigen::Matrix<S, 2, 1> Dh = ds * h + g * mh * m;
    // Uniform row: M11 lambda0' = C_T - T_qs(lambda0) - (V_T q / det) t e_c . (lambda_h - skew).
    xdot[0] = in.omega * (thrust_balance - VT * S(kSkewCoupling) * inv_den / det * mh) / S(kMassUniform);
    xdot[1] = in.omega * (load[0] - Dh[0]) / S(kMassHarmonic);
    xdot[2] = in.omega * (load[1] - Dh[1]) / S(kMassHarmonic);
  }

  /// The aerodynamic first-harmonic flap moments (a1c, a1s) per I_beta Omega^2 (the blade
  /// lift's moment about the hub): eq. (4)'s forcing less its inertial and spring parts,
  /// a = beta'' + C_in beta' + K_in beta - f_in with C_in the Coriolis terms (+-2), K_in =
  /// lambda_beta^2 - 1 and f_in = (2 pbar, -2 qbar) the gyroscopic terms (quasi-steady
  /// flapping: beta'' = beta' = 0).
  template <class S>
  static Eigen::Matrix<S, 2, 1> aero_flap_moments(const MainRotorInput<S>& in, const MainRotorOutput<S>& out) {
    const S k = in.lambda_beta2 - S(1.0);
    const S inv_om2 = S(1.0) / (in.omega * in.omega);
    return Eigen::Matrix<S, 2, 1>(
        out.beta_accel[1] * inv_om2 + S(2.0) * in.dbeta1s + k * out.beta[1] - S(2.0) * in.pbar,
        out.beta_accel[2] * inv_om2 - S(2.0) * in.dbeta1c + k * out.beta[2] + S(2.0) * in.qbar);
  }

  /// The disc's uniform inflow from the wake's state lambda0 (ground effect, MainRotor).
  template <class S>
  static S disc_inflow(const MainRotor& mr, const MainRotorInput<S>& in, const S& lambda0) {
    if (!mr.ground_effect()) return lambda0;
    return ground_effect_inflow<S>(lambda0, in.mu_x * in.mu_x + in.mu_y * in.mu_y, in.ground);
  }

 private:
  InflowModel model_;
  double sigma_a_half_ = 0.0, lock_per_density_ = 0.0;
};

}  // namespace simmodheli
