#pragma once
// One run's solver settings, as Drake's SimulatorConfig and ApplySimulatorConfig: an
// accuracy preset (or none), the overrides a user gives (method by name, tolerances, step
// bound, order, the input-change policy), resolved in one place into the IntegratorOptions
// and InputChange that every runner takes (Simulator, the closed loop, the batches, the
// Monte Carlo runs, the environments, the FMU).
#include <Eigen/Core>
#include <optional>
#include <string>

#include "simmodheli/model/helicopter.hpp"
#include "simmodheli/simulation/accuracy.hpp"
#include "simmodheli/numerics/integrator.hpp"
#include "simmodheli/simulation/simulation.hpp"

namespace simmodheli {

struct SolverSettings {
  /// The preset the overrides start from; none: CVODE's BDF at rtol 1e-6, atol 1e-8 with
  /// InputChange::Restart (kPlainRtol, kPlainAtol).
  std::optional<Accuracy> accuracy;
  /// A name of method_table() ("bdf", "adams", "rk4", "etdrk4" or an ARKODE table).
  std::optional<std::string> method;
  std::optional<double> rtol;
  /// A scalar absolute tolerance (it replaces a preset's per-state ones) ...
  std::optional<double> atol;
  /// ... or one per state (when not empty; it wins over atol).
  Eigen::VectorXd atol_vector;
  long max_steps = 100000;  ///< between two output times (samples)
  /// The largest step, the step itself of the fixed-step methods (IntegratorOptions::max_step).
  std::optional<double> max_step;
  std::optional<int> max_order;
  std::optional<bool> stability_limit_detection;
  std::optional<InputChange> on_input_change;

  /// Every setting once, with its doc: v(name, member pointer, doc). The bindings (the
  /// constructor by name, the attributes, repr, SolverSettings.fields()) and the Python
  /// runners' argument lists (_solver_settings.NAMES) read it; a new setting is one line here.
  template <class Visitor>
  static void fields(Visitor&& v) {
    v("accuracy", &SolverSettings::accuracy,
      "the accuracy preset the overrides start from: 'fast', 'balanced' or 'accurate' (None: BDF at rtol 1e-6, "
      "atol 1e-8, 'restart')");
    v("method", &SolverSettings::method,
      "the method by name: 'bdf', 'adams', 'rk4', 'etdrk4', 'adaptive_etdrk4' or an ARKODE explicit table");
    v("rtol", &SolverSettings::rtol, "relative tolerance");
    v("atol", &SolverSettings::atol, "scalar absolute tolerance (it replaces a preset's per-state ones)");
    v("atol_vector", &SolverSettings::atol_vector,
      "absolute tolerances, one per state (when given, it wins over atol)");
    v("max_steps", &SolverSettings::max_steps, "steps allowed between two output times (samples)");
    v("max_step", &SolverSettings::max_step,
      "the largest step; the step itself of the fixed-step methods, the base step of adaptive_etdrk4");
    v("max_order", &SolverSettings::max_order, "largest order of BDF (1..5) or Adams (1..12); 0: the largest");
    v("stability_limit_detection", &SolverSettings::stability_limit_detection,
      "BDF: CVODE's stability-limit detection");
    v("on_input_change", &SolverSettings::on_input_change,
      "what the integrator does where the input jumps: 'continue', 'restart' or 'restart_keep_step'");
  }
};

/// The tolerances of the settings without a preset.
inline constexpr double kPlainRtol = 1e-6;
inline constexpr double kPlainAtol = 1e-8;

/// The preset's options for this model (accuracy_preset), or the plain ones, with the
/// overrides applied in the order of the fields; std::invalid_argument naming a bad method.
/// The options are checked when an integrator is built from them (IntegratorOptions::validate).
AccuracyPreset apply_solver_settings(const Helicopter& model, const SolverSettings& settings);

}  // namespace simmodheli
