#pragma once
// Trim on helical trajectories, eqs. (25)-(28): constant speed V, flight-path angle gamma
// (climb positive), turn rate psi_dot and sideslip. Unknowns: the four inputs, the roll and
// pitch attitude, the heading relative to the track (when V > 0) and every flapping and bar
// state; the body velocity and rates follow from the trajectory (eqs. 26-27):
//   v = R(lambda)^T V (cos gamma, 0, -sin gamma)   (track along north at t = 0, NED)
//   w = Q(lambda)^-1 (0, 0, psi_dot)
// Equations: the derivatives of u v w p q r and of the rotor states vanish, and (V > 0)
// the sideslip asin(v/V) equals the requested one. With a variable rotor speed the rotor
// speed and the governor's integral are unknowns too (their derivatives vanish: the
// governor holds mr_omega); with the throttle input the throttle is the unknown and the
// rotor speed is held at mr_omega. Solved by Powell's hybrid method
// (Eigen's HybridNonLinearSolver, MINPACK's hybrj) with the exact Jacobian from
// automatic differentiation.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "simmodheli/model/helicopter.hpp"

namespace simmodheli {

struct TrimCondition {
  double speed = 0.0;              ///< V [m/s], along the trajectory
  double flight_path_angle = 0.0;  ///< gamma [rad], climb positive
  double turn_rate = 0.0;          ///< psi_dot [rad/s], positive turning right (clockwise from above)
  double sideslip = 0.0;           ///< [rad], asin(v / V)
  double altitude = 0.0;           ///< [m]
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What a converged trim must also be to count as a trim of a flying helicopter (checked by
/// trim(), the one place every trim path goes through): its state inside the model's state
/// bounds (Helicopter::state_bound_violation: among them 0 < omega), upright (|phi| and
/// |theta| below 90 deg) unless allow_inverted, its inputs within the actuator limits
/// (limit_theta0 ... limit_theta0t) unless allow_beyond_limits, and a throttle in [0, 1].
struct TrimChecks {
  bool allow_beyond_limits = false;  ///< accept inputs beyond the actuator limits (still named in beyond_limits)
  bool allow_inverted = false;       ///< accept |phi| or |theta| >= 90 deg
};

struct TrimResult {
  bool success = false;
  std::string message;        ///< the solver's verdict, and why a converged iterate is not a trim
  std::string beyond_limits;  ///< the inputs beyond their actuator limits, by name ("" if none)
  Eigen::VectorXd x;          ///< the full state at t = 0 (psi = heading, position (0, 0, -altitude))
  Eigen::VectorXd u;          ///< the model's n_inputs() inputs
  Eigen::VectorXd residuals;  ///< one per equation, names in residual_names
  std::vector<std::string> residual_names;
  double residual_norm = 0.0;
  long function_evaluations = 0, jacobian_evaluations = 0, iterations = 0;
};

/// Trim the helicopter on the helix `condition`, starting from `guess` (a previous trim,
/// e.g. for continuation) if given. Never throws for a solver failure: success = false
/// with the last iterate and the residuals (also for a converged iterate that fails
/// `checks`); throws std::invalid_argument for bad input.
TrimResult trim(const Helicopter& model, const TrimCondition& condition, const TrimResult* guess = nullptr,
                double tolerance = 1e-10, long max_evaluations = 2000, const TrimChecks& checks = {});

}  // namespace simmodheli
