#pragma once
// The per-step arithmetic of the Gymnasium environments (simmodheli.envs, fleet.py): the
// observation, the reward's cost and the termination of m helicopters from their body
// states, in one call instead of some seventy numpy calls on arrays of m numbers (the
// vector environment's Python overhead). The transcendental functions stay with the
// caller (numpy's cos and sin of the Euler angles, exp of the cost), and every other
// operation here is the IEEE operation of the numpy formula, in the same order, on
// each member alone (this file is compiled without floating-point contraction): the
// numbers are those of the numpy code bit for bit, and a member's do not depend on the
// others (the vector environment equals its single environments).
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace simmodheli {

using EnvRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The observation layout of docs/envs.md: u v w p q r phi theta, wrap(psi), the position
/// error and the velocity error in the heading frame, the heading error, the previous action.
inline constexpr int kEnvObservations = 20;

struct EnvRewardTerms {
  /// 1 / scale^2 of the position, velocity, heading and rate errors in the cost.
  double position = 1.0, velocity = 1.0, heading = 1.0, rate = 1.0;
  /// Terminate where cos(phi) cos(theta) < cos_tilt, |z error| > altitude_band, or
  /// (x error^2 + y error^2) > max_distance_sq (NaN: no such bound), or the cost is not finite.
  double cos_tilt = -1.0;
  double altitude_band = std::numeric_limits<double>::quiet_NaN();
  double max_distance_sq = std::numeric_limits<double>::quiet_NaN();

  /// Every term once, with its doc: v(name, member pointer, doc) (the bindings read it).
  template <class Visitor>
  static void fields(Visitor&& v) {
    v("position", &EnvRewardTerms::position, "1 / scale^2 of the position error in the cost [1/m^2]");
    v("velocity", &EnvRewardTerms::velocity, "1 / scale^2 of the velocity error [s^2/m^2]");
    v("heading", &EnvRewardTerms::heading, "1 / scale^2 of the heading error [1/rad^2]");
    v("rate", &EnvRewardTerms::rate, "1 / scale^2 of the body rates [s^2/rad^2]");
    v("cos_tilt", &EnvRewardTerms::cos_tilt, "terminate where cos(phi) cos(theta) < cos_tilt");
    v("altitude_band", &EnvRewardTerms::altitude_band, "terminate where |z error| > altitude_band [m] (NaN: never)");
    v("max_distance_sq", &EnvRewardTerms::max_distance_sq,
      "terminate where x error^2 + y error^2 > max_distance_sq [m^2] (NaN: never)");
  }
};

/// An angle wrapped to [-pi, pi): numpy's remainder(a + pi, 2 pi) - pi, bit for bit.
double env_wrap_angle(double a);

/// One member's reward cost |e|^2 weighted, its action-rate cost |rate|^2, its termination.
struct EnvCost {
  double cost = 0.0, rate_cost = 0.0;
  bool terminated = false;
};

/// One member's observation obs[kEnvObservations] (no noise) from its body states body[12]
/// (u v w p q r phi theta psi x y z), the cosines and sines of phi, theta, psi, its
/// reference[7] (position, velocity (NED), heading) and prev_action[4]; with the action
/// rate[4] (not null), its costs and termination in out (as env_evaluate below).
void env_evaluate_member(const double* body, const double* cos, const double* sin, const double* reference,
                         const double* prev_action, const double* rate, const EnvRewardTerms& terms, double* obs,
                         EnvCost& out);

/// The observations, and with the action rates the reward's cost and the terminations,
/// of m members.
struct EnvEvaluation {
  EnvRows obs;                                        ///< (kEnvObservations, m), no noise
  Eigen::VectorXd cost, rate_cost;                    ///< (m): |e|^2 weighted, |rate|^2
  Eigen::Matrix<bool, Eigen::Dynamic, 1> terminated;  ///< (m), see EnvRewardTerms
};

/// body (12, m): the rows u v w p q r phi theta psi x y z; cos, sin (3, m): of phi, theta,
/// psi; reference (m, 7): the reference position (NED), velocity (NED) and heading at each
/// member's step; prev_action (m, 4); rate (m, 4) or null: the action rates. With rate,
/// cost[i] = w_pos |e_pos|^2 + w_vel |e_vel|^2 + w_psi e_psi^2 + w_rate (p^2 + q^2 + r^2)
/// (the errors of obs rows 9..15), rate_cost[i] = |rate_i|^2 and terminated[i]; without,
/// only obs. std::invalid_argument on a size mismatch.
EnvEvaluation env_evaluate(const Eigen::Ref<const EnvRows>& body, const Eigen::Ref<const EnvRows>& cos,
                           const Eigen::Ref<const EnvRows>& sin, const Eigen::Ref<const EnvRows>& reference,
                           const Eigen::Ref<const EnvRows>& prev_action, const EnvRows* rate,
                           const EnvRewardTerms& terms);

/// One axis of the environments' Dryden gust filters (envs/gusts.py): `order` (1 or 2)
/// filter states from `offset` in the members' gust state, x+ = F x + L n (L lower
/// triangular), gust = C x (C scaled by the axis' sigma).
struct EnvGustAxis {
  int axis = 0;  ///< 0 u, 1 v, 2 w (the turbulence frame)
  int offset = 0;
  int order = 1;
  double F[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  double L[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  double C[2] = {0.0, 0.0};
};

/// The environments' gust filters: the wind (m, 3) NED [m/s] of the members' filter
/// states X (m, dim), the turbulence frame rotated by the track and the mean wind added,
/// and the states one sample on, X_next = F X + L W for the standard normals W (m, dim).
/// As envs/gusts.py's formulas, bit for bit.
struct EnvGusts {
  std::vector<EnvGustAxis> axes;
  double cos_track = 1.0, sin_track = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  /// The filter states per member (the axes' orders summed); std::invalid_argument if an
  /// axis does not fit.
  int dim() const;
  /// One member: wind[3] of its filter states X[dim], X_next[dim] for the normals W[dim].
  void step_member(const double* X, const double* W, double* wind, double* X_next) const;
  void step(const Eigen::Ref<const EnvRows>& X, const Eigen::Ref<const EnvRows>& W, EnvRows& wind,
            EnvRows& X_next) const;
};

}  // namespace simmodheli
