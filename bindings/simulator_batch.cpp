// Bindings of SimulatorBatch: N helicopters stepped in one call, the GIL released.
#include <array>
#include <optional>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/batch/env_fleet.hpp>
#include <simmodheli/batch/env_step.hpp>
#include <simmodheli/errors.hpp>
#include <simmodheli/batch/simulator_batch.hpp>

#include "bindings.hpp"
#include "field_table.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {
using RowMatrix = SimulatorBatch::RowMatrix;

// A numpy view of a member array of an EnvFleet (owner keeps the fleet alive).
template <class M>
py::array view(M& m, py::handle owner, bool vector = false) {
  using T = typename M::Scalar;
  if (vector) return py::array_t<T>({m.size()}, {static_cast<py::ssize_t>(sizeof(T))}, m.data(), owner);
  return py::array_t<T>({m.rows(), m.cols()},
                        {static_cast<py::ssize_t>(m.cols() * sizeof(T)), static_cast<py::ssize_t>(sizeof(T))}, m.data(),
                        owner);
}

std::vector<char> mask_of(const std::optional<py::array_t<bool, py::array::c_style | py::array::forcecast>>& active,
                          int n, const char* who) {
  std::vector<char> mask;
  if (!active) return mask;
  if (active->ndim() != 1 || active->shape(0) != n)
    throw std::invalid_argument(std::string(who) + ": active: expected " + std::to_string(n) +
                                " booleans, got shape of " + std::to_string(active->size()) + " values");
  auto a = active->unchecked<1>();
  mask.resize(n);
  for (int i = 0; i < n; ++i) mask[i] = a(i) ? 1 : 0;
  return mask;
}

template <class M>
void member_view(py::class_<EnvFleet>& c, const char* name, M EnvFleet::*field, bool vector, const char* doc) {
  c.def_property_readonly(
      name,
      [field, vector](py::object self) {
        EnvFleet& f = self.cast<EnvFleet&>();
        return view(f.*field, self, vector);
      },
      doc);
}

py::array_t<bool> failed_array(const SimulatorBatch& b) {
  py::array_t<bool> out(b.size());
  auto f = out.mutable_unchecked<1>();
  for (int i = 0; i < b.size(); ++i) f(i) = b.failed()[i] != 0;
  return out;
}
}  // namespace

void bind_simulator_batch(py::module_& m) {
  py::class_<SimulatorBatch>(m, "SimulatorBatch",
                             "N helicopters, each a Simulator (zero-order hold), stepped with one call. A member "
                             "whose solver fails is flagged (failed, messages) instead of raising, and is left out "
                             "of later steps until it is reset.")
      .def(py::init([](std::vector<std::shared_ptr<Helicopter>> models, const RowMatrix& x0,
                       const IntegratorOptions& options, InputChange on_input_change, int rk4_substeps) {
             std::vector<std::shared_ptr<const Helicopter>> cm(models.begin(), models.end());
             if (rk4_substeps != 0)
               return std::make_unique<SimulatorBatch>(std::move(cm), x0, RungeKutta4{rk4_substeps});
             return std::make_unique<SimulatorBatch>(std::move(cm), x0, options, on_input_change);
           }),
           "models"_a, "x0"_a, py::arg_v("options", IntegratorOptions(), "IntegratorOptions()"),
           "on_input_change"_a = InputChange::Continue, "rk4_substeps"_a = 0,
           "models: one HelicopterModel per member (same model options); x0: (N, n_states) initial states at "
           "t = 0; options: IntegratorOptions of every member's Simulator (with method etdrk4, e.g. the 'fast' "
           "preset, the batch's own ETDRK4 members: the Jacobian and phi functions per member at its first step "
           "after a reset, shared by members starting from the same model, state, input and wind; the results "
           "those of Simulators with the same options bit for bit); on_input_change: InputChange policy; "
           "rk4_substeps: 0 for CVODE, n >= 1 for the classical Runge-Kutta method with n fixed substeps per "
           "step instead (no error control; options and on_input_change are then unused).")
      .def_property("threads", &SimulatorBatch::threads, &SimulatorBatch::set_threads,
                    "Worker threads stepping the members (1: in the calling thread, the default; setting 0 takes one "
                    "per hardware thread). The results are the same bit for bit whatever the count.")
      .def_property_readonly("rk4_substeps", &SimulatorBatch::rk4_substeps,
                             "0 for CVODE and ETDRK4, else RK4 substeps.")
      .def_property_readonly("exponential", &SimulatorBatch::exponential,
                             "Whether the members are the batch's ETDRK4 members (options.method etdrk4).")
      .def_property_readonly("size", &SimulatorBatch::size, "The number of members N.")
      .def_property_readonly("n_states", &SimulatorBatch::n_states)
      .def(
          "step",
          [](SimulatorBatch& b, const RowMatrix& inputs, double dt, std::optional<RowMatrix> wind,
             std::optional<py::array_t<bool, py::array::c_style | py::array::forcecast>> active) {
            const RowMatrix empty;
            const std::vector<char> mask = mask_of(active, b.size(), "SimulatorBatch.step");
            {
              py::gil_scoped_release release;  // pure C++ from here
              b.step(inputs, dt, wind ? *wind : empty, mask);
            }
            return py::make_tuple(RowMatrix(b.states()), failed_array(b));
          },
          "inputs"_a, "dt"_a, "wind"_a = py::none(), "active"_a = py::none(),
          "Hold inputs (N, 4) [rad] over dt [s] on each active, not failed member; wind: (N, 3) NED [m/s] held "
          "with them, or None to keep each member's; active: N booleans, or None for all. Returns (states "
          "(N, n_states), failed (N,) booleans).")
      .def(
          "reset",
          [](SimulatorBatch& b, int i, const Eigen::VectorXd& x, double t,
             std::optional<std::shared_ptr<Helicopter>> model) {
            if (model && *model)
              b.reset(i, *model, x, t);
            else
              b.reset(i, x, t);
          },
          "i"_a, "x"_a, "t"_a = 0.0, "model"_a = py::none(),
          "Restart member i at (t, x) in calm air, clearing its failure; with a model, on a new Simulator of "
          "that model.")
      .def("linearize_at", &SimulatorBatch::linearize_at, "i"_a, "x"_a, "u"_a,
           "ETDRK4: after reset(i, ...), member i's linear part is the exact Jacobian at (x, u) in calm air and its "
           "phi functions instead of the Jacobian at its first step; one, computed once, for every member given the "
           "same model and point bit for bit.")
      .def_property_readonly("states", &SimulatorBatch::states, "The members' states, (N, n_states).")
      .def_property_readonly("failed", &failed_array, "Which members' solvers failed since their last reset.")
      .def_property_readonly(
          "messages",
          [](const SimulatorBatch& b) {
            std::vector<std::string> out;
            for (int i = 0; i < b.size(); ++i) out.push_back(b.message(i));
            return out;
          },
          "The SolverError message of each failed member ('' for the others).")
      .def("time", &SimulatorBatch::time, "i"_a, "The time of member i [s].")
      .def(
          "model", [](const SimulatorBatch& b, int i) { return std::const_pointer_cast<Helicopter>(b.model(i)); },
          "i"_a, "The HelicopterModel of member i.")
      .def("stats", &SimulatorBatch::stats, "i"_a,
           "Member i's counters: CVODE's since its Simulator was made, or for RK4 and ETDRK4 the steps and "
           "right-hand sides (ETDRK4: and the Jacobians taken for it).");

  // The environments' per-step arithmetic (batch/env_step.hpp), beside the batch stepper they use.
  py::class_<EnvGusts>(m, "EnvGusts",
                       "The environments' Dryden gust filters (envs/gusts.py) stepped for many members in one call.")
      .def(py::init([](const std::vector<int>& axis, const std::vector<int>& order,
                       const std::vector<Eigen::MatrixXd>& F, const std::vector<Eigen::MatrixXd>& L,
                       const std::vector<Eigen::VectorXd>& C, double cos_track, double sin_track,
                       const Eigen::Vector3d& mean) {
             const std::size_t n = axis.size();
             if (order.size() != n || F.size() != n || L.size() != n || C.size() != n)
               throw std::invalid_argument("EnvGusts: axis, order, F, L and C need one entry per axis");
             EnvGusts g;
             int offset = 0;
             for (std::size_t a = 0; a < n; ++a) {
               EnvGustAxis x;
               x.axis = axis[a];
               x.order = order[a];
               x.offset = offset;
               if (x.order < 1 || x.order > 2) throw std::invalid_argument("EnvGusts: order must be 1 or 2");
               check_size("EnvGusts: rows of F", x.order, F[a].rows());
               check_size("EnvGusts: columns of F", x.order, F[a].cols());
               check_size("EnvGusts: rows of L", x.order, L[a].rows());
               check_size("EnvGusts: columns of L", x.order, L[a].cols());
               check_size("EnvGusts: length of C", x.order, C[a].size());
               for (int r = 0; r < x.order; ++r) {
                 x.C[r] = C[a][r];
                 for (int j = 0; j < x.order; ++j) {
                   x.F[r][j] = F[a](r, j);
                   x.L[r][j] = L[a](r, j);
                 }
               }
               offset += x.order;
               g.axes.push_back(x);
             }
             g.cos_track = cos_track;
             g.sin_track = sin_track;
             g.mean = mean;
             g.dim();  // checks the axes
             return g;
           }),
           "axis"_a, "order"_a, "F"_a, "L"_a, "C"_a, "cos_track"_a, "sin_track"_a, "mean"_a,
           "Per axis with turbulence (0 u, 1 v, 2 w): its order (1 or 2), F and L (order x order; x+ = F x + L n, "
           "L lower triangular) and C (order; gust = C x, sigma included); the track's cosine and sine; the mean "
           "wind (NED) [m/s].")
      .def_property_readonly("dim", &EnvGusts::dim, "Filter states per member.")
      .def(
          "step",
          [](const EnvGusts& g, const Eigen::Ref<const EnvRows>& X, const Eigen::Ref<const EnvRows>& W) {
            EnvRows wind, next;
            g.step(X, W, wind, next);
            return py::make_tuple(std::move(wind), std::move(next));
          },
          "X"_a, "W"_a,
          "(wind (m, 3) NED [m/s] of the filter states X (m, dim), the states one sample on for the standard "
          "normals W (m, dim)).");
  // The fleet's settings, from their tables (EnvRewardTerms::fields(), EnvFleetSettings::fields()).
  const auto to_python = [](const auto& v) { return py::cast(v); };
  py::class_<EnvRewardTerms> terms(m, "EnvRewardTerms", "The environments' reward weights and termination bounds.");
  bind_field_table(
      terms, "EnvRewardTerms", "term",
      [](auto& out, const char* name, const py::handle& v) { cast_field(out, "EnvRewardTerms", name, v); }, to_python);
  py::class_<EnvFleetSettings> fleet_settings(
      m, "EnvFleetSettings", "The configuration of an EnvFleet (envs/config.py's EnvConfig, resolved).");
  bind_field_table(
      fleet_settings, "EnvFleetSettings", "setting",
      [](auto& out, const char* name, const py::handle& v) {
        if constexpr (std::is_same_v<std::remove_reference_t<decltype(out)>, EnvGusts>) {
          if (v.is_none()) {
            out = EnvGusts();  // no axes: calm air
            return;
          }
        }
        cast_field(out, "EnvFleetSettings", name, v);
      },
      to_python);
  using ActiveMask = std::optional<py::array_t<bool, py::array::c_style | py::array::forcecast>>;
  py::class_<EnvFleet> fleet(
      m, "EnvFleet",
      "The environments' step in one call (envs/fleet.py): action scaling, noise, gusts, the "
      "SimulatorBatch's sample, observation, reward terms, termination, truncation. The members' "
      "arrays are numpy views of the fleet's own (read and written in place).");
  fleet
      .def(py::init([](SimulatorBatch& batch, const EnvFleetSettings& settings, const Eigen::VectorXf& high) {
             return std::make_unique<EnvFleet>(batch, settings, high);
           }),
           py::keep_alive<1, 2>(), "batch"_a, "settings"_a, "high"_a,
           "batch: the members' SimulatorBatch; settings: EnvFleetSettings; high (20) float32: the observation "
           "Box's upper bounds.")
      .def_property_readonly("size", &EnvFleet::size)
      .def_property_readonly("width", &EnvFleet::width, "Standard normals a member draws per step.")
      .def(
          "exhausted",
          [](const EnvFleet& f, ActiveMask active) { return f.exhausted(mask_of(active, f.size(), "EnvFleet")); },
          "active"_a = py::none(), "The members of active whose noise block is used up (draw them a new one).")
      .def(
          "step",
          [](EnvFleet& f, const Eigen::Ref<const RowMatrix>& actions, ActiveMask active, int limit) {
            const std::vector<char> mask = mask_of(active, f.size(), "EnvFleet.step");
            py::gil_scoped_release release;  // pure C++ from here
            return f.step(actions, mask, limit);
          },
          "actions"_a, "active"_a, "limit"_a,
          "One sample of the active members (None: all) with actions (N, 4) in [-1, 1], truncating at limit "
          "samples: -1 (nothing done) if a noise block is used up, else the number of refused samples.")
      .def("reset_member", &EnvFleet::reset_member, "i"_a, "x"_a, "gust"_a, "noise"_a,
           "Start member i's episode at x (its batch member reset there) with its gust filter state and the "
           "first observation's noise.")
      .def(
          "refusal",
          [](const EnvFleet& f, int i) {
            const EnvRefusal& r = f.refusal(i);
            return py::make_tuple(r.observation, r.value);
          },
          "i"_a, "(the first observation outside the Box or -1 for a failed integration, its value).");
  // The member arrays as numpy views of the fleet's memory.
  member_view(fleet, "states", &EnvFleet::states, false, "(N, n_states) of the last accepted samples");
  member_view(fleet, "u_applied", &EnvFleet::u_applied, false, "(N, 4) [rad], at the stops");
  member_view(fleet, "saturated", &EnvFleet::saturated, false, "(N, 4): which inputs are at a stop");
  member_view(fleet, "wind", &EnvFleet::wind, false, "(N, 3) NED [m/s]");
  member_view(fleet, "prev_action", &EnvFleet::prev_action, false, "(N, 4)");
  member_view(fleet, "gust_state", &EnvFleet::gust_state, false, "(N, dim)");
  member_view(fleet, "block", &EnvFleet::block, false, "(N, noise_block * width): the noise rows");
  member_view(fleet, "cursor", &EnvFleet::cursor, true, "(N,): the next row of each block");
  member_view(fleet, "k", &EnvFleet::k, true, "(N,): samples since the episode's start");
  member_view(fleet, "obs", &EnvFleet::obs, false, "(N, 20) float32: the last observations");
  member_view(fleet, "high", &EnvFleet::high, true, "(20,) float32: the Box's upper bounds");
  member_view(fleet, "neg_cost", &EnvFleet::neg_cost, true, "(N,): -cost of the last step");
  member_view(fleet, "rate_term", &EnvFleet::rate_term, true, "(N,): the action-rate term of the last step");
  member_view(fleet, "terminated", &EnvFleet::terminated, false, "(N, 1)");
  member_view(fleet, "truncated", &EnvFleet::truncated, false, "(N, 1)");
  member_view(fleet, "refused", &EnvFleet::refused, false, "(N, 1): the last step refused the sample");

  m.def(
      "env_evaluate",
      [](const Eigen::Ref<const EnvRows>& body, const Eigen::Ref<const EnvRows>& cos,
         const Eigen::Ref<const EnvRows>& sin, const Eigen::Ref<const EnvRows>& reference,
         const Eigen::Ref<const EnvRows>& prev_action, const std::optional<EnvRows>& rate,
         const EnvRewardTerms& terms) -> py::object {
        EnvEvaluation e = env_evaluate(body, cos, sin, reference, prev_action, rate ? &*rate : nullptr, terms);
        if (!rate) return py::cast(std::move(e.obs));
        return py::make_tuple(std::move(e.obs), std::move(e.cost), std::move(e.rate_cost), std::move(e.terminated));
      },
      "body"_a, "cos"_a, "sin"_a, "reference"_a, "prev_action"_a, "rate"_a, "terms"_a,
      "The environments' observations (20, m) of m members (simmodheli.envs): body (12, m) rows u v w p q r phi "
      "theta psi x y z; cos, sin (3, m) of phi theta psi (numpy's); reference (m, 7) position, velocity (NED) and "
      "heading; prev_action (m, 4). With rate (m, 4), the action rates (or None: obs alone): (obs, cost, rate_cost, "
      "terminated) with "
      "the EnvRewardTerms terms: the weights (position, velocity, heading, rate) = 1 / scale^2, terminated where "
      "cos(phi) cos(theta) < cos_tilt, |z error| > altitude_band, x/y error^2 > max_distance_sq (NaN: no bound) "
      "or the cost is not finite. The numbers of the numpy formulas bit for bit.");
}

}  // namespace simmodheli::bindings
