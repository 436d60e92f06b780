// Bindings of the batch runner (batch/run_batch.hpp): many closed-loop runs, open-loop
// runs or trims in one call, on a C++ thread pool with the GIL released. The cases come
// as stacked arrays (one row or slab per case) and the results go back the same way, so
// that a batch of thousands of cases costs a few Python calls, not thousands.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/batch/run_batch.hpp>
#include <simmodheli/errors.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {

using P = HelicopterParameters;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The per-case models: the nominal model itself when no parameter varies (the model is
// stateless), else its parameters with the columns of `values` in the fields `keys` and
// its ModelOptions copied whole, so that every model option (flapping, bar, rotor speed,
// ground, and any later one) reaches the cases without a field-by-field list here.
std::vector<ModelSpec> model_specs(const std::shared_ptr<const Helicopter>& nominal,
                                   const std::vector<std::string>& keys, const Array& values, std::size_t n_cases) {
  std::vector<double P::*> fields;
  for (const auto& key : keys) {
    const P::Field* found = nullptr;
    for (const auto& f : P::fields())
      if (key == f.key) found = &f;
    if (!found) throw std::invalid_argument("run_batch: unknown parameter key '" + key + "'");
    if (!found->real) throw std::invalid_argument("run_batch: " + key + " is an integer parameter and cannot vary");
    fields.push_back(found->real);
  }
  if (values.ndim() != 2 || static_cast<std::size_t>(values.shape(0)) != n_cases ||
      static_cast<std::size_t>(values.shape(1)) != keys.size()) {
    std::ostringstream os;
    os << "run_batch: values: expected shape (" << n_cases << ", " << keys.size() << "), got (";
    for (py::ssize_t d = 0; d < values.ndim(); ++d) os << (d ? ", " : "") << values.shape(d);
    os << ")";
    throw std::invalid_argument(os.str());
  }
  std::vector<ModelSpec> specs(n_cases);
  for (std::size_t i = 0; i < n_cases; ++i) {
    if (fields.empty()) {
      specs[i].model = nominal;
      continue;
    }
    specs[i].parameters = nominal->parameters();
    specs[i].options = nominal->options();
    for (std::size_t j = 0; j < fields.size(); ++j)
      specs[i].parameters.*(fields[j]) = values.data()[i * fields.size() + j];
  }
  return specs;
}

std::shared_ptr<const Helicopter> nominal_model(const std::shared_ptr<Helicopter>& model) {
  if (!model) throw std::invalid_argument("run_batch: model is None (expected a HelicopterModel)");
  return model;
}

void expect_shape(const char* name, const Array& a, std::initializer_list<py::ssize_t> shape) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  std::size_t d = 0;
  for (py::ssize_t s : shape) {
    if (ok && s >= 0 && a.shape(static_cast<py::ssize_t>(d)) != s) ok = false;
    ++d;
  }
  if (ok) return;
  std::ostringstream os;
  os << "run_batch: " << name << ": expected shape (";
  d = 0;
  for (py::ssize_t s : shape) os << (d++ ? ", " : "") << (s >= 0 ? std::to_string(s) : std::string("any"));
  os << "), got (";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) os << (k ? ", " : "") << a.shape(k);
  os << ")";
  throw std::invalid_argument(os.str());
}

// Slab i of a (cases, rows, cols) C-ordered array as a column-major Eigen matrix.
Eigen::MatrixXd slab(const Array& a, std::size_t i) {
  const auto rows = a.shape(1), cols = a.shape(2);
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(
      a.data() + static_cast<py::ssize_t>(i) * rows * cols, rows, cols);
  return m;
}

Eigen::VectorXd row(const Array& a, std::size_t i) {
  const auto cols = a.shape(1);
  return Eigen::Map<const Eigen::VectorXd>(a.data() + static_cast<py::ssize_t>(i) * cols, cols);
}

// run_batch from Python, the GIL released while the cases run: progress(done, total) is
// called with the GIL (an exception it raises, or Ctrl-C, stops the batch and comes out
// of the call; False cancels the cases not yet started).
template <class Case>
auto run_released(const std::vector<Case>& cases, int threads, ThreadPool* pool, const py::object& progress) {
  BatchOptions o;
  o.threads = threads;
  o.pool = pool;
  o.progress = [progress](std::size_t done, std::size_t total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!progress.is_none()) {
      py::object r = progress(done, total);
      if (py::isinstance<py::bool_>(r) && !r.cast<bool>()) return false;
    }
    return true;
  };
  py::gil_scoped_release release;
  return run_batch(cases, o);
}

template <class T>
py::array_t<T> zeros(std::vector<py::ssize_t> shape, T fill) {
  py::array_t<T> a(shape);
  std::fill(a.mutable_data(), a.mutable_data() + a.size(), fill);
  return a;
}

py::dict stats_dict(const std::vector<IntegratorStats>& s, const std::vector<long>& restarts) {
  const auto n = static_cast<py::ssize_t>(s.size());
  py::array_t<long> steps(n), rhs(n), jac(n), etf(n), ncf(n), rst(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    steps.mutable_at(i) = s[i].steps;
    rhs.mutable_at(i) = s[i].rhs_evals;
    jac.mutable_at(i) = s[i].jac_evals;
    etf.mutable_at(i) = s[i].error_test_failures;
    ncf.mutable_at(i) = s[i].nonlinear_convergence_failures;
    rst.mutable_at(i) = restarts.empty() ? 0 : restarts[i];
  }
  return py::dict("steps"_a = steps, "rhs_evals"_a = rhs, "jac_evals"_a = jac, "error_test_failures"_a = etf,
                  "nonlinear_convergence_failures"_a = ncf, "restarts_after_failure"_a = rst);
}

py::dict closed_loop_batch(const std::shared_ptr<Helicopter>& model, const std::vector<std::string>& keys,
                           const Array& values, const DController& design, const Array& references,
                           bool relative_references, const Array& noise, const Array& wind,
                           std::optional<std::vector<double>> trim_condition, const Array& x0, const Array& u0,
                           const IntegratorOptions& options, InputChange on_input_change,
                           const std::vector<int>& states, int threads, std::optional<ThreadPool*> pool,
                           const py::object& progress, WindInterpolation wind_interpolation) {
  const auto controller = std::make_shared<const DController>(design);  // shared by the cases, copied per run
  expect_shape("values", values, {-1, static_cast<py::ssize_t>(keys.size())});
  const auto n_cases = static_cast<std::size_t>(values.shape(0));
  const auto nominal = nominal_model(model);
  if (nominal->n_inputs() != kInputs) {
    std::ostringstream os;  // the single run's refusal (simulate_closed_loop), once for the batch
    os << "run_closed_loop_batch: the model has " << nominal->n_inputs()
       << " inputs (a throttle input); the controller commands the 4 blade-pitch inputs: fly "
          "rotor_speed = governed (the governor holds the throttle) or constant";
    throw std::invalid_argument(os.str());
  }
  std::vector<ModelSpec> specs = model_specs(nominal, keys, values, n_cases);
  const int n = nominal->n_states();
  expect_shape("references", references, {4, -1});
  const py::ssize_t N = references.shape(1);
  const bool noisy = noise.size() > 0, windy = wind.size() > 0;
  if (noisy) expect_shape("noise", noise, {static_cast<py::ssize_t>(n_cases), -1, -1});
  if (windy) expect_shape("wind", wind, {static_cast<py::ssize_t>(n_cases), -1, -1});
  const bool explicit_start = x0.size() > 0;
  if (explicit_start) {
    expect_shape("x0", x0, {static_cast<py::ssize_t>(n_cases), n});
    expect_shape("u0", u0, {static_cast<py::ssize_t>(n_cases), 4});
  } else if (!trim_condition) {
    throw std::invalid_argument("run_closed_loop_batch: give x0 and u0, or a trim condition");
  }
  if (trim_condition && trim_condition->size() != 5)
    throw std::invalid_argument(
        "run_closed_loop_batch: trim: expected (speed, flight_path_angle, turn_rate, "
        "sideslip, altitude)");
  for (int s : states)
    if (s < 0 || s >= n)
      throw std::invalid_argument("run_closed_loop_batch: state index " + std::to_string(s) + " out of range [0, " +
                                  std::to_string(n) + ")");
  Eigen::MatrixXd refs =
      Eigen::Map<const Eigen::Matrix<double, 4, Eigen::Dynamic, Eigen::RowMajor>>(references.data(), 4, N);
  std::vector<ClosedLoopCase> cases(n_cases);
  for (std::size_t i = 0; i < n_cases; ++i) {
    ClosedLoopCase& c = cases[i];
    c.model = std::move(specs[i]);
    c.controller = controller;
    if (trim_condition) {
      const auto& t = *trim_condition;
      c.trim = TrimCondition{t[0], t[1], t[2], t[3], t[4]};
    }
    if (explicit_start) {
      c.x0 = row(x0, i);
      c.u0 = row(u0, i);
    }
    c.relative_references = relative_references;
    c.inputs.references = refs;
    if (noisy) c.inputs.noise = slab(noise, i);
    if (windy) c.inputs.wind = slab(wind, i);
    c.inputs.wind_interpolation = wind_interpolation;
    c.options = options;
    c.on_input_change = on_input_change;
  }
  const auto out = run_released(cases, threads, pool.value_or(nullptr), progress);
  // Stack the results: (cases, rows, samples + 1), NaN after a failure.
  const auto C = static_cast<py::ssize_t>(n_cases), S = static_cast<py::ssize_t>(states.size()), T = N + 1;
  auto X = zeros<double>({C, S, T}, kNaN), U = zeros<double>({C, 4, T}, kNaN), E = zeros<double>({C, 4, T}, kNaN);
  auto SAT = zeros<bool>({C, 4, T}, false);
  auto X0 = zeros<double>({C, n}, kNaN), U0 = zeros<double>({C, 4}, kNaN);
  py::array_t<bool> success(C);
  py::array_t<long> samples(C);
  py::list messages;
  std::vector<IntegratorStats> stats(n_cases);
  std::vector<long> restarts(n_cases, 0);
  auto x = X.mutable_unchecked<3>();
  auto u = U.mutable_unchecked<3>();
  auto e = E.mutable_unchecked<3>();
  auto sat = SAT.mutable_unchecked<3>();
  auto x0o = X0.mutable_unchecked<2>();
  auto u0o = U0.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < C; ++i) {
    const ClosedLoopOutcome& o = out[static_cast<std::size_t>(i)];
    success.mutable_at(i) = o.success;
    messages.append(o.message);
    samples.mutable_at(i) = o.solution.samples;
    stats[static_cast<std::size_t>(i)] = o.solution.stats;
    restarts[static_cast<std::size_t>(i)] = o.solution.restarts_after_failure;
    if (o.x0.size() == n) {
      for (int k = 0; k < n; ++k) x0o(i, k) = o.x0[k];
      for (int k = 0; k < 4; ++k) u0o(i, k) = o.u0[k];
    }
    const auto m = std::min<py::ssize_t>(o.solution.x.cols(), T);
    for (py::ssize_t j = 0; j < m; ++j) {
      for (py::ssize_t s = 0; s < S; ++s) x(i, s, j) = o.solution.x(states[static_cast<std::size_t>(s)], j);
      for (int k = 0; k < 4; ++k) {
        u(i, k, j) = o.solution.u(k, j);
        e(i, k, j) = o.solution.error(k, j);
        sat(i, k, j) = o.solution.saturated(k, j);
      }
    }
  }
  return py::dict("success"_a = success, "message"_a = messages, "samples"_a = samples, "x"_a = X, "u"_a = U,
                  "error"_a = E, "saturated"_a = SAT, "x0"_a = X0, "u0"_a = U0,
                  "stats"_a = stats_dict(stats, restarts));
}

py::dict trim_batch(const std::shared_ptr<Helicopter>& model, const std::vector<std::string>& keys, const Array& values,
                    const Array& conditions, const Array& guess_x, const Array& guess_u, bool jacobians,
                    double tolerance, long max_evaluations, bool allow_beyond_limits, bool allow_inverted, int threads,
                    std::optional<ThreadPool*> pool, const py::object& progress) {
  expect_shape("conditions", conditions, {-1, 5});
  const auto n_cases = static_cast<std::size_t>(conditions.shape(0));
  const auto nominal = nominal_model(model);
  std::vector<ModelSpec> specs = model_specs(nominal, keys, values, n_cases);
  const int n = nominal->n_states(), m = nominal->n_inputs();
  const bool guessed = guess_x.size() > 0;
  if (guessed) {
    expect_shape("guess_x", guess_x, {static_cast<py::ssize_t>(n_cases), n});
    expect_shape("guess_u", guess_u, {static_cast<py::ssize_t>(n_cases), m});
  }
  std::vector<TrimCase> cases(n_cases);
  for (std::size_t i = 0; i < n_cases; ++i) {
    TrimCase& c = cases[i];
    c.model = std::move(specs[i]);
    const Eigen::VectorXd cond = row(conditions, i);
    c.condition = TrimCondition{cond[0], cond[1], cond[2], cond[3], cond[4]};
    if (guessed) {
      c.guess.emplace();
      c.guess->x = row(guess_x, i);
      c.guess->u = row(guess_u, i);
    }
    c.tolerance = tolerance;
    c.max_evaluations = max_evaluations;
    c.jacobians = jacobians;
    c.checks = TrimChecks{allow_beyond_limits, allow_inverted};
  }
  const auto out = run_released(cases, threads, pool.value_or(nullptr), progress);
  const auto C = static_cast<py::ssize_t>(n_cases);
  auto X = zeros<double>({C, n}, kNaN), U = zeros<double>({C, m}, kNaN), RN = zeros<double>({C}, kNaN);
  auto A = zeros<double>({jacobians ? C : 0, n, n}, kNaN), B = zeros<double>({jacobians ? C : 0, n, m}, kNaN);
  py::array_t<bool> success(C);
  py::array_t<long> iterations(C), evaluations(C);
  py::list messages;
  for (py::ssize_t i = 0; i < C; ++i) {
    const TrimOutcome& o = out[static_cast<std::size_t>(i)];
    success.mutable_at(i) = o.success;
    messages.append(o.message);
    iterations.mutable_at(i) = o.trim.iterations;
    evaluations.mutable_at(i) = o.trim.function_evaluations;
    if (o.trim.x.size() == n) {
      for (int k = 0; k < n; ++k) X.mutable_at(i, k) = o.trim.x[k];
      for (int k = 0; k < m; ++k) U.mutable_at(i, k) = o.trim.u[k];
      RN.mutable_at(i) = o.trim.residual_norm;
    }
    if (jacobians && o.A.size() > 0)
      for (int r = 0; r < n; ++r) {
        for (int k = 0; k < n; ++k) A.mutable_at(i, r, k) = o.A(r, k);
        for (int k = 0; k < m; ++k) B.mutable_at(i, r, k) = o.B(r, k);
      }
  }
  return py::dict("success"_a = success, "message"_a = messages, "x"_a = X, "u"_a = U, "residual_norm"_a = RN,
                  "iterations"_a = iterations, "function_evaluations"_a = evaluations, "A"_a = A, "B"_a = B);
}

py::dict open_loop_batch(const std::shared_ptr<Helicopter>& model, const std::vector<std::string>& keys,
                         const Array& values, const Array& x0, double t_final, const Array& u,
                         const Eigen::VectorXd& t_eval, const IntegratorOptions& options, const Array& wind_ned,
                         int threads, std::optional<ThreadPool*> pool, const py::object& progress) {
  const auto nominal = nominal_model(model);
  const int n = nominal->n_states();
  expect_shape("x0", x0, {-1, n});
  const auto n_cases = static_cast<std::size_t>(x0.shape(0));
  expect_shape("u", u, {static_cast<py::ssize_t>(n_cases), nominal->n_inputs()});
  const bool windy = wind_ned.size() > 0;
  if (windy) expect_shape("wind_ned", wind_ned, {static_cast<py::ssize_t>(n_cases), 3});
  if (t_eval.size() == 0) throw std::invalid_argument("run_open_loop_batch: t_eval is empty");
  std::vector<ModelSpec> specs = model_specs(nominal, keys, values, n_cases);
  std::vector<OpenLoopCase> cases(n_cases);
  for (std::size_t i = 0; i < n_cases; ++i) {
    OpenLoopCase& c = cases[i];
    c.model = std::move(specs[i]);
    c.x0 = row(x0, i);
    c.t_final = t_final;
    c.u = row(u, i);
    c.t_eval = t_eval;
    c.options = options;
    if (windy) c.wind_ned = row(wind_ned, i);
  }
  const auto out = run_released(cases, threads, pool.value_or(nullptr), progress);
  const auto C = static_cast<py::ssize_t>(n_cases), T = t_eval.size();
  auto X = zeros<double>({C, n, T}, kNaN);
  py::array_t<bool> success(C);
  py::list messages;
  std::vector<IntegratorStats> stats(n_cases);
  for (py::ssize_t i = 0; i < C; ++i) {
    const OpenLoopOutcome& o = out[static_cast<std::size_t>(i)];
    success.mutable_at(i) = o.success;
    messages.append(o.message);
    stats[static_cast<std::size_t>(i)] = o.solution.stats;
    for (py::ssize_t j = 0; j < std::min<py::ssize_t>(o.solution.x.cols(), T); ++j)
      for (int k = 0; k < n; ++k) X.mutable_at(i, k, j) = o.solution.x(k, j);
  }
  return py::dict("success"_a = success, "message"_a = messages, "x"_a = X, "stats"_a = stats_dict(stats, {}));
}

}  // namespace

void bind_run_batch(py::module_& m) {
  py::class_<ThreadPool>(m, "ThreadPool",
                         "A C++ thread pool for the batch runner: reuse one across calls to save starting threads.")
      .def(py::init<int>(), "threads"_a = 0, "threads: worker threads (0: one per hardware thread).")
      .def_property_readonly("size", &ThreadPool::size, "The number of worker threads.");
  m.def("default_threads", &ThreadPool::default_threads, "The number of threads 0 stands for.");
  const char* common =
      " model: the nominal HelicopterModel (its parameters, and its model options, all of them, for every case); "
      "keys, values: the parameters that vary, values (cases, len(keys)) (one row "
      "per case, also with no keys); "
      "threads (0: one per hardware thread, 1: in the calling thread) or pool: a ThreadPool; progress(done, total): "
      "called on this thread with the GIL (return False to cancel the cases not yet started). The GIL is released "
      "while the cases run; a failed case is marked (success False, message) and the others complete.";
  m.def(
      "run_closed_loop_batch", &closed_loop_batch, "model"_a, "keys"_a, "values"_a, "controller"_a, "references"_a,
      "relative_references"_a, "noise"_a, "wind"_a, "trim"_a, "x0"_a, "u0"_a, "options"_a, "on_input_change"_a,
      "states"_a, "threads"_a = 0, "pool"_a = py::none(), "progress"_a = py::none(),
      "wind_interpolation"_a = WindInterpolation::Hold,
      (std::string(
           "Closed-loop cases (simmodheli::run_batch): references (4, N) shared, with "
           "relative_references the start's z and psi added; noise (cases, n_states, N) and wind "
           "(cases, 3, N) held over each sample or, with wind_interpolation=linear, (cases, 3, N + 1) "
           "interpolated linearly, or empty; trim: (speed, flight_path_angle, turn_rate, sideslip, altitude) to start "
           "each case from its own trim (x0, u0, if given, the guess), or None to start from x0 (cases, "
           "n_states), u0 (cases, 4); states: the state indices to return. Returns a dict of stacked "
           "arrays (cases first; NaN after a failure).") +
       common)
          .c_str());
  m.def("run_trim_batch", &trim_batch, "model"_a, "keys"_a, "values"_a, "conditions"_a, "guess_x"_a, "guess_u"_a,
        "jacobians"_a = false, "tolerance"_a = 1e-10, "max_evaluations"_a = 2000, "allow_beyond_limits"_a = false,
        "allow_inverted"_a = false, "threads"_a = 0, "pool"_a = py::none(), "progress"_a = py::none(),
        (std::string("Trims: conditions (cases, 5) rows (speed, flight_path_angle, turn_rate, sideslip, altitude); "
                     "guess_x (cases, n), guess_u (cases, n_inputs) or empty; jacobians: also A (cases, n, n) and "
                     "B (cases, n, n_inputs) at each trim; allow_beyond_limits, allow_inverted: as for trim.") +
         common)
            .c_str());
  m.def("run_open_loop_batch", &open_loop_batch, "model"_a, "keys"_a, "values"_a, "x0"_a, "t_final"_a, "u"_a,
        "t_eval"_a, "options"_a, "wind_ned"_a, "threads"_a = 0, "pool"_a = py::none(), "progress"_a = py::none(),
        (std::string("Open-loop runs under constant inputs: x0 (cases, n), u (cases, n_inputs) (with a throttle input, "
                     "5), output at t_eval (shared), "
                     "wind_ned (cases, 3) or empty. Returns x (cases, n, len(t_eval)), NaN after a failure.") +
         common)
            .c_str());
}

}  // namespace simmodheli::bindings
