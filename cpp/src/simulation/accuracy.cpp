#include "simmodheli/simulation/accuracy.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace simmodheli {

std::string to_string(Accuracy a) {
  switch (a) {
    case Accuracy::Fast: return "fast";
    case Accuracy::Balanced: return "balanced";
    case Accuracy::Accurate: return "accurate";
  }
  throw std::invalid_argument("to_string: unknown Accuracy " + std::to_string(static_cast<int>(a)));
}

Accuracy accuracy_from_string(const std::string& name) {
  for (Accuracy a : {Accuracy::Fast, Accuracy::Balanced, Accuracy::Accurate})
    if (name == to_string(a)) return a;
  throw std::invalid_argument("accuracy = '" + name + "' is not one of fast, balanced, accurate");
}

namespace {
bool is_rotor_rate(const std::string& s) { return s.rfind("beta", 0) == 0 && s.size() > 4 && s.substr(s.size() - 4) == "_dot"; }
bool is_rotor_angle(const std::string& s) { return s.rfind("beta", 0) == 0 && !is_rotor_rate(s); }
bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
bool is_servo_position(const std::string& s) { return s.rfind("theta", 0) == 0 && ends_with(s, "_servo"); }
bool is_servo_rate(const std::string& s) { return s.rfind("theta", 0) == 0 && ends_with(s, "_servo_dot"); }
}  // namespace

Eigen::VectorXd state_atol(const Helicopter& model, double scale, double rotor_rate_atol) {
  return state_atol(model.state_names(), scale, rotor_rate_atol);
}

Eigen::VectorXd state_atol(const std::vector<std::string>& names, double scale, double rotor_rate_atol) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    std::ostringstream os;
    os << "state_atol: scale = " << scale << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
  if (!(rotor_rate_atol >= 0.0) || !std::isfinite(rotor_rate_atol)) {
    std::ostringstream os;
    os << "state_atol: rotor_rate_atol = " << rotor_rate_atol << " must be finite and >= 0 (0: the rule)";
    throw std::invalid_argument(os.str());
  }
  Eigen::VectorXd atol(static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& s = names[i];
    double a;
    if (s == "u" || s == "v" || s == "w")
      a = 1e-4;  // body velocities [m/s]: 0.1 mm/s, 1e-4 of a 1 m/s manoeuvre
    else if (s == "p" || s == "q" || s == "r")
      a = 1e-5;  // body rates [rad/s]: 6e-4 deg/s, ~1e-3 of the commanded rates
    else if (s == "phi" || s == "theta" || s == "psi")
      a = 1e-5;  // Euler angles [rad]: 6e-4 deg
    else if (s == "x" || s == "y" || s == "z")
      a = 1e-4;  // position [m]: 0.1 mm; beyond metres rtol takes over
    else if (is_rotor_rate(s))
      a = 1e-3;  // flapping and bar rates [rad/s]: at 160..320 rad/s an angle ripple of ~6e-6 rad
    else if (is_rotor_angle(s))
      a = 1e-5;  // rotor and bar flapping angles [rad]: 6e-4 deg
    else if (s == "omega")
      a = 1e-3;  // rotor speed [rad/s]: 1e-5 of the head speed
    else if (s == "governor_integral")
      a = 1e-4;  // the governor's integral [rad]: a throttle of 2e-6
    else if (is_servo_rate(s))
      a = 1e-4;  // servo rates [rad/s]: up to the rate limit of a few rad/s
    else if (is_servo_position(s))
      a = 1e-5;  // servo positions, the blade pitch [rad]: 6e-4 deg, as the flapping angles
    else if (s.rfind("bristle_", 0) == 0)
      a = 1e-7;  // the skids' LuGre bristle deflections [m]: 1e-4 of the 1 mm presliding range
    else
      throw std::invalid_argument("state_atol: no tolerance rule for state '" + s + "'");
    a *= scale;
    if (rotor_rate_atol > 0.0 && is_rotor_rate(s)) a = rotor_rate_atol;
    atol[static_cast<Eigen::Index>(i)] = a;
  }
  return atol;
}

AccuracyPreset accuracy_preset(const Helicopter& model, Accuracy accuracy) {
  return accuracy_preset(model.state_names(), accuracy);
}

AccuracyPreset accuracy_preset(const std::vector<std::string>& names, Accuracy accuracy) {
  // Measured by bench/bench_accuracy.py (paper manoeuvre and doublet against an rtol 1e-10
  // reference); docs/integrators.md gives the figures and the reasons.
  AccuracyPreset p;
  p.on_input_change = InputChange::Continue;
  IntegratorOptions& o = p.options;
  o.max_steps = 1000000;
  switch (accuracy) {
    case Accuracy::Fast: {
      // BDF capped at order 2 (A-stable: BDF3..5 are unstable near the imaginary axis, where
      // the bar's and the advancing flap's 51 Hz modes lie), steps of ~2 samples' worth of
      // the slow dynamics; the rotor angles' absolute tolerance tight enough that a sharp
      // input (the doublet) keeps every state group within a quarter of its excursion.
      o.method = Method::Bdf;
      o.max_order = 2;
      o.rtol = 3e-4;
      o.atol_vector = state_atol(names, 2.0, 3e-2);
      for (std::size_t i = 0; i < names.size(); ++i)
        if (is_rotor_angle(names[i])) o.atol_vector[static_cast<Eigen::Index>(i)] = 2e-6;
      break;
    }
    case Accuracy::Balanced:
      // ARK4(3)6L's explicit table: its 4.0-long imaginary-axis stability interval takes the
      // 323 rad/s bar mode in ~9 ms steps, resolved, with no Jacobian or linear algebra; an
      // input change at a sample costs one evaluation (no history to restart).
      o.method = Method::Erk;
      o.erk_table = ErkTable::Ark436L2SA_6_3_4;
      o.rtol = 1e-5;
      o.atol_vector = state_atol(names, 0.1);
      break;
    case Accuracy::Accurate:
      // Fehlberg 8(7): the fewest evaluations per unit time at tolerances near 1e-8.
      o.method = Method::Erk;
      o.erk_table = ErkTable::Fehlberg_13_7_8;
      o.rtol = 5e-8;
      o.atol = 5e-10;
      break;
  }
  return p;
}

}  // namespace simmodheli
