#include "simmodheli/simulation/accuracy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace simmodheli {

namespace {
// The presets by name, with what each is (measured by bench/bench_accuracy.py against an
// rtol 1e-10 reference on the paper's 12 s manoeuvre and an open-loop theta1c doublet from
// hover; docs/integrators.md gives the figures).
constexpr std::array<AccuracyInfo, 3> kAccuracies{{
    {Accuracy::Fast, "fast",
     "Cox & Matthews' exponential RK4 (ETDRK4: the Jacobian at the first step integrated exactly, the remainder "
     "by four stages) with fixed steps of at most 3.5 / Omega (one to a 50 Hz sample; with servos also 1.4 / "
     "their omega_n): a cost known in advance, the same in calm air, in gusts and under sensor noise (the Monte "
     "Carlo preset); on a sharp input every state group within 1 % of its excursion (CVODE BDF2 when the skids' "
     "stiff bristles are states)"},
    {Accuracy::Balanced, "balanced",
     "the default: the error-controlled ETDRK4 (adaptive_etdrk4: fast's split, step bound and relinearization rule "
     "with an embedded error estimate, and step doubling where that fails, rtol 3e-3, closed_loop_atol x 3): "
     "fast's cost where fast is accurate, and every state group within 3.5 % of its excursion where it is not (a "
     "throttle cut, a collective dump to near-zero thrust, the skids, sensor noise)"},
    {Accuracy::Accurate, "accurate",
     "ARKODE explicit Fehlberg 8(7), rtol 5e-8, atol 5e-10: every group within 1e-6 of its excursion (the former "
     "BDF rtol 1e-7 preset: 5e-5), at that preset's speed"},
}};
}  // namespace

const std::vector<AccuracyInfo>& accuracy_table() {
  static const std::vector<AccuracyInfo> table(kAccuracies.begin(), kAccuracies.end());
  return table;
}

std::string to_string(Accuracy a) {
  for (const AccuracyInfo& e : kAccuracies)
    if (e.accuracy == a) return e.name;
  throw std::invalid_argument("to_string: unknown Accuracy " + std::to_string(static_cast<int>(a)));
}

Accuracy accuracy_from_string(const std::string& name) {
  std::string known;
  for (const AccuracyInfo& e : kAccuracies) {
    if (name == e.name) return e.accuracy;
    known += known.empty() ? e.name : std::string(", ") + e.name;
  }
  throw std::invalid_argument("accuracy = '" + name + "' is not one of " + known);
}

namespace {
// The state's row (state_table.hpp) by name; std::invalid_argument for a name no block has.
const StateRow& row_of(const std::string& name) {
  const StateTableEntry* e = find_state_row(name);
  if (!e) throw std::invalid_argument("state_atol: no tolerance rule for state '" + name + "'");
  return *e->row;
}
bool is_rotor_angle(const std::string& s) {
  const StateTableEntry* e = find_state_row(s);
  return e && e->row->rotor == RotorRole::Angle;
}
// "balanced" (adaptive_etdrk4): its rtol, and the scale of its state_atol (bench/bench_accuracy.py).
constexpr double kBalancedRtol = 3e-3;
constexpr double kBalancedAtolScale = 3.0;
bool has_bristles(const std::vector<std::string>& names) {
  for (const auto& s : names)
    if (const StateTableEntry* e = find_state_row(s); e && e->block == &kStateBlocks[static_cast<int>(Block::Ground)])
      return true;
  return false;
}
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
    const StateRow& row = row_of(names[i]);  // each state's tolerance is its row's
    double a = row.atol * scale;
    if (rotor_rate_atol > 0.0 && row.rotor == RotorRole::Rate) a = rotor_rate_atol;
    atol[static_cast<Eigen::Index>(i)] = a;
  }
  return atol;
}

AccuracyPreset accuracy_preset(const Helicopter& model, Accuracy accuracy) {
  AccuracyPreset p = accuracy_preset(model.state_names(), accuracy, model.parameters().mr_omega);
  const bool exponential = p.options.method == Method::Etdrk4 || p.options.method == Method::AdaptiveEtdrk4;
  if (exponential && model.options().servos) {
    // A servo's poles lie at |lambda| = omega_n, arccos(zeta) from the negative real axis.
    // ETDRK4 integrates them exactly while the servo is linear, but a rate-limited servo
    // moves its linear part into the explicitly integrated remainder: h omega_n <= 1.4
    // keeps that inside the stability region of the underlying four-stage scheme (RK4's
    // reaches at least 2.78 there). The 10 Hz rc_standard servo is at 1.4 at 22 ms.
    const HelicopterParameters& q = model.parameters();
    const double w = std::max(q.servo_frequency, q.tail_servo_frequency);
    p.options.max_step = std::min(p.options.max_step, kFastStepTimesServoFrequency / w);
  }
  return p;
}

AccuracyPreset accuracy_preset(const std::vector<std::string>& names, Accuracy accuracy, double rotor_speed) {
  // Measured by bench/bench_accuracy.py (paper manoeuvre and doublet against an rtol 1e-10
  // reference); docs/integrators.md gives the figures and the reasons.
  AccuracyPreset p;
  p.on_input_change = InputChange::Continue;
  IntegratorOptions& o = p.options;
  o.max_steps = 1000000;
  switch (accuracy) {
    case Accuracy::Balanced:
    case Accuracy::Fast: {
      if (accuracy == Accuracy::Fast && has_bristles(names)) {
        // The skids' LuGre bristles relax at sigma0 |v| / mu (thousands per second while
        // sliding): stiff, beyond any explicit method's stability. BDF capped at order 2
        // (A-stable: BDF3..5 are unstable near the imaginary axis, where the 51 Hz rotor
        // and bar modes lie); the tight rotor-angle tolerance keeps a sharp input within a
        // quarter of each group's excursion.
        o.method = Method::Bdf;
        o.max_order = 2;
        o.rtol = 3e-4;
        o.atol_vector = state_atol(names, 2.0, 3e-2);
        for (std::size_t i = 0; i < names.size(); ++i)
          if (is_rotor_angle(names[i])) o.atol_vector[static_cast<Eigen::Index>(i)] = 2e-6;
        break;
      }
      if (accuracy == Accuracy::Balanced) {
        // The error-controlled ETDRK4 (adaptive_etdrk4): fast's split, step bound and
        // relinearization rule, with the embedded estimate and the ladder of steps; L is also
        // taken again where the error test keeps rejecting (docs/integrators.md). Without the
        // rotor speed (the names-only overload) the base step is the whole output interval.
        o.method = Method::AdaptiveEtdrk4;
        o.max_step = rotor_speed > 0.0 && std::isfinite(rotor_speed) ? kFastStepTimesOmega / rotor_speed : 0.0;
        o.relinearization_threshold = kFastRelinearizationThreshold;
        o.rtol = kBalancedRtol;
        o.atol_vector = state_atol(names, kBalancedAtolScale);
        break;
      }
      // Cox & Matthews' ETDRK4 with fixed steps and the Jacobian at the first step as its
      // exact linear part: a cost known in advance, the same in calm air, in gusts and under
      // sensor noise (an error-controlled method resolves every rotor transient that a jump
      // of the held command starts, and with sensor noise the command jumps at every
      // sample). The 51 Hz rotor and bar modes, which bound every explicit method's step
      // (the classical RK4 needed h = 0.7 / Omega, 5 steps a 50 Hz sample, for a quarter of
      // the doublet's rotor-rate excursion), are integrated exactly; the remainder varies on
      // the body's time scales. h = 3.5 / Omega (0.56 of a revolution, 21.7 ms at 161 rad/s)
      // takes a 50 Hz sample in one step of 4 evaluations, with the rotor and bar rates of
      // the doublet and the paper manoeuvre within 1 % of their excursion
      // (bench/bench_accuracy.py; docs/integrators.md).
      if (!(rotor_speed > 0.0) || !std::isfinite(rotor_speed)) {
        std::ostringstream os;
        os << "accuracy_preset: 'fast' sets its fixed step from the rotor speed, but rotor_speed = " << rotor_speed
           << " rad/s (give the model, or its mr_omega)";
        throw std::invalid_argument(os.str());
      }
      o.method = Method::Etdrk4;
      o.max_step = kFastStepTimesOmega / rotor_speed;
      // The rotor and bar modes move with the rotor speed: a throttle cut leaves them in the
      // remainder of a frozen L (72 % off in the flapping rates); L is taken again where
      // Omega has moved by 3 % of mr_omega (docs/integrators.md).
      o.relinearization_threshold = kFastRelinearizationThreshold;
      o.rtol = 1e-4;  // unused by ETDRK4; set for a user who switches the method
      o.atol_vector = state_atol(names, 1.0);
      break;
    }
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
