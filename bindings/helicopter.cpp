// Bindings of the assembled helicopter model (eqs. 1-24).
#include <limits>
#include <optional>
#include <type_traits>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/errors.hpp>
#include <simmodheli/model/helicopter.hpp>

#include "bindings.hpp"
#include "field_table.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {
py::dict loads_dict(const Loads<double>& l) { return py::dict("force"_a = l.force, "moment"_a = l.moment); }

template <class E>
void bind_enum(py::module_& m) {  // names and docs from the EnumTable (model/state_table.hpp)
  py::enum_<E> e(m, EnumTable<E>::kName, EnumTable<E>::kDoc);
  for (const auto& item : EnumTable<E>::kItems) e.value(item.name, item.value, item.doc);
}

// An option's value from Python: an enumerator or its name; a bool.
template <class E>
E option_value(const char* option, const py::handle& v) {
  if (py::isinstance<py::str>(v)) {
    const std::string name = v.cast<std::string>();
    std::string names;
    for (const auto& item : EnumTable<E>::kItems) {
      if (name == item.name) return item.value;
      names += std::string(names.empty() ? "" : ", ") + item.name;
    }
    throw std::invalid_argument(std::string(option) + " = '" + name + "' is not one of " + names);
  }
  return v.cast<E>();
}
bool option_value(bool*, const char*, const py::handle& v) { return v.cast<bool>(); }
template <class E>
E option_value(E*, const char* option, const py::handle& v) {
  return option_value<E>(option, v);
}

// ModelOptions from positional values and keywords (fields_from_args_kwargs).
ModelOptions model_options_from(const py::tuple& args, const py::dict& kwargs) {
  return fields_from_args_kwargs<ModelOptions>("HelicopterModel", "option", args, kwargs,
                                               [](auto& out, const char* name, const py::handle& v) {
                                                 using T = std::remove_reference_t<decltype(out)>;
                                                 out = option_value(static_cast<T*>(nullptr), name, v);
                                               });
}

// The options as a dict of name: value (enumerators, bools), in fields() order.
py::dict options_dict(const ModelOptions& o) {
  py::dict d;
  ModelOptions::fields([&](const char* name, auto member, const char*) { d[name] = py::cast(o.*member); });
  return d;
}

// The option table: name, doc, default and, for an enumeration, its items (name, doc).
template <class E>
py::list items_of(E*) {
  py::list items;
  for (const auto& item : EnumTable<E>::kItems) items.append(py::make_tuple(item.name, item.doc));
  return items;
}
py::list items_of(bool*) { return py::list(); }
template <class E>
py::object default_value(E v) {
  return py::str(enum_name(v));
}
py::object default_value(bool v) { return py::bool_(v); }

py::list option_table() {
  py::list out;
  const ModelOptions defaults;
  ModelOptions::fields([&](const char* name, auto member, const char* doc) {
    using T = std::remove_const_t<std::remove_reference_t<decltype(defaults.*member)>>;
    out.append(py::dict("name"_a = name, "doc"_a = doc, "default"_a = default_value(defaults.*member),
                        "type"_a = std::is_same_v<T, bool> ? "bool" : "enum",
                        "items"_a = items_of(static_cast<T*>(nullptr))));
  });
  return out;
}

const char* trim_start_name(TrimStart s) {
  switch (s) {
    case TrimStart::Zero: return "zero";
    case TrimStart::RotorSpeed: return "mr_omega";
    case TrimStart::HalfThrottle: return "half throttle";
    case TrimStart::EngineSpeed: return "engine_gear_ratio mr_omega";
    case TrimStart::Pitch: return "starting pitch";
    case TrimStart::HoverInflow: return "hover inflow";
  }
  return "?";
}

py::dict row_dict(const StateTableEntry& e) {
  const StateRow& r = *e.row;
  return py::dict("name"_a = r.name, "unit"_a = r.unit, "group"_a = r.group, "block"_a = e.block->name,
                  "option"_a = e.block->option, "doc"_a = r.doc, "bound"_a = bound_rule(r.bound), "atol"_a = r.atol,
                  "trim_unknown"_a = r.trim_unknown, "trim_start"_a = trim_start_name(r.trim_start));
}
}  // namespace

void bind_helicopter(py::module_& m) {
  ModelOptions::fields([&](const char*, auto member, const char*) {  // each option's enumeration
    using T = std::decay_t<decltype(ModelOptions{}.*member)>;
    if constexpr (!std::is_same_v<T, bool>) bind_enum<T>(m);
  });
  m.def("model_options", &option_table,
        "The model options (ModelOptions::fields()): dicts of name, doc, default, type ('enum' or 'bool') and "
        "items ((name, doc) of each enumerator).");
  m.def(
      "state_rows",
      [] {
        py::list out;
        for (const StateTableEntry& e : state_table()) out.append(row_dict(e));
        return out;
      },
      "Every state of every block (model/state_table.hpp), in block order: dicts of name, unit, group, block, "
      "option (the option that enables the block), doc, bound (its rule), atol (the absolute tolerance at rtol "
      "1e-4), trim_unknown, trim_start.");
  py::class_<Helicopter, std::shared_ptr<Helicopter>> cls(m, "HelicopterModel", "The stateless C++ helicopter model.");
  cls.def(py::init([](const HelicopterParameters& p, const py::args& args, const py::kwargs& kwargs) {
            return std::make_shared<Helicopter>(p, model_options_from(args, kwargs));
          }),
          "params"_a,
          "HelicopterModel(params, *options, **options): params a HelicopterParameters; the options (model_options(), "
          "by position in its order or by name; enumerators or their names): flapping (dynamic or quasi_steady), "
          "flybar (second_order, first_order or none), rotor_speed (constant, governed, throttle or free), ground "
          "(the skid landing gear on flat terrain at ground_altitude and ground effect on the main rotor), servos "
          "(each blade-pitch input through a rate- and position-limited second-order servo, 8 states).")
      // Pickled as its construction arguments (the model is stateless): the parameters and a
      // dict of the options, so that a pickle without a newer option loads with its default.
      .def(py::pickle([](const Helicopter& h) { return py::make_tuple(h.parameters(), options_dict(h.options())); },
                      [](const py::tuple& t) {
                        if (t.size() == 2 && py::isinstance<py::dict>(t[1]))
                          return std::make_shared<Helicopter>(t[0].cast<HelicopterParameters>(),
                                                              model_options_from(py::tuple(), t[1].cast<py::dict>()));
                        if (t.size() < 1) throw std::invalid_argument("HelicopterModel: bad pickled state");
                        // The older form: the parameters, then the options by position.
                        return std::make_shared<Helicopter>(
                            t[0].cast<HelicopterParameters>(),
                            model_options_from(py::tuple(t[py::slice(1, t.size(), 1)]), py::dict()));
                      }));
  ModelOptions::fields([&](const char* name, auto member, const char* doc) {
    cls.def_property_readonly(
        name, [member](const Helicopter& h) { return h.options().*member; }, doc);
  });
  cls.def_property_readonly(
         "options", [](const Helicopter& h) { return options_dict(h.options()); },
         "The model options, name: value (model_options() order).")
      .def_property_readonly(
          "state_table",
          [](const Helicopter& h) {
            py::list out;
            const double big = std::numeric_limits<double>::max(), inf = std::numeric_limits<double>::infinity();
            for (int i = 0; i < h.n_states(); ++i) {
              py::dict d = row_dict(h.state_rows()[i]);
              d["lower"] = h.state_lower_bound(i) == -big ? -inf : h.state_lower_bound(i);
              d["upper"] = h.state_upper_bound(i) == big ? inf : h.state_upper_bound(i);
              out.append(d);
            }
            return out;
          },
          "Each state's row (state_names order): name, unit, group, block, option, doc, bound (its rule), lower "
          "and upper (this model's bounds, +-inf: only finite), atol, trim_unknown, trim_start.")
      .def_property_readonly("n_states", &Helicopter::n_states)
      .def_property_readonly("n_inputs", &Helicopter::n_inputs)
      .def_property_readonly("rotor_speed_offset", &Helicopter::rotor_speed_offset,
                             "Index of the state omega (variable rotor speed).")
      .def_property_readonly(
          "drivetrain_inertia", [](const Helicopter& h) { return h.drivetrain().effective_inertia(); },
          "I_eff: the inertia turning with the main rotor (main and tail rotor; the engine is behind its "
          "one-way clutch), reflected to the main shaft [kg m^2].")
      .def_property_readonly("servo_offset", &Helicopter::servo_offset,
                             "Index of the state theta0_servo (with servos).")
      .def_property_readonly(
          "gear_points",
          [](const Helicopter& h) {
            Eigen::Matrix<double, 3, LandingGear::kPoints> P;
            for (int i = 0; i < LandingGear::kPoints; ++i) P.col(i) = h.landing_gear().points()[i];
            return Eigen::MatrixXd(P);
          },
          "The skids' contact points from the centre of mass, body axes (3, 4): front left, front "
          "right, rear left, rear right.")
      .def(
          "gear_friction_use",
          [](const Helicopter& h, const Eigen::VectorXd& bristles) {
            if (bristles.size() != LandingGear::kStates)
              throw std::invalid_argument("gear_friction_use: bristles has " + std::to_string(bristles.size()) +
                                          " values, the gear has " + std::to_string(LandingGear::kStates));
            return h.landing_gear().friction_use(bristles);
          },
          "bristles"_a,
          "The largest tangential load over mu N of the contact points at rest with these bristle deflections "
          "(8 values, the states bristle_fl_x ... bristle_rr_y); below 1 while every skid sticks.")
      .def_property_readonly("state_names", &Helicopter::state_names)
      .def_property_readonly(
          "state_bounds",
          [](const Helicopter& h) {
            const double big = std::numeric_limits<double>::max(), inf = std::numeric_limits<double>::infinity();
            Eigen::VectorXd lo(h.n_states()), hi(h.n_states());
            for (int i = 0; i < h.n_states(); ++i) {
              lo[i] = h.state_lower_bound(i) == -big ? -inf : h.state_lower_bound(i);
              hi[i] = h.state_upper_bound(i) == big ? inf : h.state_upper_bound(i);
            }
            return py::make_tuple(lo, hi);
          },
          "(lower, upper): the physical bounds check_state applies to each state [SI, rad] (+-inf: "
          "only finite); the rotor speed's lower bound stands for omega > 0.")
      .def_property_readonly("input_names", &Helicopter::input_names)
      .def(
          "derivatives",
          [](const Helicopter& h, const Eigen::Ref<const Eigen::VectorXd>& x,
             const Eigen::Ref<const Eigen::VectorXd>& u, std::optional<Eigen::Vector3d> wind_ned) {
            // float64 vectors are read in place and the result written into its numpy array:
            // no copies, no Eigen vector owned by a capsule (a third of the call's cost)
            py::array_t<double> d(h.n_states());
            Eigen::Map<Eigen::VectorXd> out(d.mutable_data(), h.n_states());
            h.derivatives(x, u, out, wind_ned ? &*wind_ned : nullptr);
            return d;
          },
          "x"_a, "u"_a, "wind_ned"_a = py::none(),
          "dx/dt for the state x (state_names) and the inputs u (input_names) [SI, rad]; wind_ned: a "
          "uniform wind (north, east, down) [m/s] or None.")
      .def(
          "derivatives_columns",
          [](const Helicopter& h, const Eigen::MatrixXd& X, const Eigen::MatrixXd& U) {
            check_size("derivatives_columns: rows of X", h.n_states(), X.rows());
            check_size("derivatives_columns: rows of U", h.n_inputs(), U.rows());
            check_size("derivatives_columns: columns of U (one per column of X)", X.cols(), U.cols());
            Eigen::MatrixXd D(h.n_states(), X.cols());
            {
              py::gil_scoped_release nogil;
              for (Eigen::Index k = 0; k < X.cols(); ++k) {
                auto d = D.col(k);
                h.derivatives<double>(X.col(k), U.col(k), d);
              }
            }
            return D;
          },
          "X"_a, "U"_a,
          "dx/dt for each column of X (n_states, m) under the matching column of U (n_inputs, m), in still air, "
          "in one C++ call (a vectorised derivatives; also how the benchmarks time the right-hand side).")
      .def(
          "jacobian",
          [](const Helicopter& h, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
             std::optional<Eigen::Vector3d> wind_ned) {
            Eigen::MatrixXd A(h.n_states(), h.n_states()), B(h.n_states(), h.n_inputs());
            h.jacobian(x, u, A, B, wind_ned ? &*wind_ned : nullptr);
            return py::make_tuple(A, B);
          },
          "x"_a, "u"_a, "wind_ned"_a = py::none(),
          "Exact Jacobians (automatic differentiation): (A = df/dx, B = df/du); wind_ned as for derivatives.")
      .def(
          "component_loads",
          [](const Helicopter& h, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            const ComponentLoads<double> c = h.component_loads(x, u);
            py::dict out;
            out["main_rotor"] = loads_dict(c.main_rotor);
            out["tail_rotor"] = loads_dict(c.tail_rotor);
            out["fuselage"] = loads_dict(c.fuselage);
            out["tailplane"] = loads_dict(c.tailplane);
            out["fin"] = loads_dict(c.fin);
            out["total"] = loads_dict(c.total);
            out["main_rotor_thrust_coefficient"] = c.mr_thrust_coefficient;
            out["main_rotor_lambda0"] = c.mr_lambda0;
            out["main_rotor_lambda1c"] = c.mr_lambda1c;
            out["main_rotor_lambda1s"] = c.mr_lambda1s;
            out["main_rotor_torque"] = c.mr_torque;
            out["tail_rotor_thrust"] = c.tr_thrust;
            out["tail_rotor_lambda0"] = c.tr_lambda0;
            out["tail_rotor_torque"] = c.tr_torque;
            out["density"] = c.density;
            out["rotor_speed"] = c.rotor_speed;
            out["rotor_speed_dot"] = c.rotor_speed_dot;
            out["throttle"] = c.throttle;
            out["engine_torque"] = c.engine_torque;
            out["engine_power"] = c.engine_torque * c.rotor_speed;
            out["engine_speed"] = c.engine_speed;
            out["clutch_torque"] = c.clutch_torque;
            out["beta"] = Eigen::Vector3d(c.beta);
            out["blade_cyclic"] = Eigen::Vector2d(c.blade_cyclic);
            out["blade_pitch"] = Eigen::Vector4d(c.blade_pitch);
            out["landing_gear"] = loads_dict(c.landing_gear);
            out["gear_penetration"] = c.gear_penetration;
            out["rotor_height"] = c.rotor_height;
            out["ground_effect"] = c.ground_effect;
            return out;
          },
          "x"_a, "u"_a,
          "Force [N] and moment [N m] of each component at the centre of mass in body axes "
          "(main_rotor, tail_rotor, fuselage, tailplane, fin, landing_gear, total), rotor quantities and, "
          "with the ground, gear_penetration [m] (the deepest contact point; negative: its height above "
          "the ground), rotor_height [m] (the hub's) and ground_effect ((R/4h)^2).")
      .def_property_readonly("main_rotor_tip_speed", [](const Helicopter& h) { return h.main_rotor().tip_speed(); })
      .def(
          "main_rotor_lock_number", [](const Helicopter& h, double rho) { return h.main_rotor().lock_number(rho); },
          "rho"_a, "gamma = rho c a R^4 / I_beta.")
      .def(
          "flybar_lock_number", [](const Helicopter& h, double rho) { return h.flybar().lock_number(rho); }, "rho"_a,
          "Eq. (23): gamma_f = rho c_f a_0f (R2^4 - R1^4) / I_beta_f, I_beta_f the flapping inertia per paddle.")
      .def_property_readonly("flybar_inertia", [](const Helicopter& h) { return h.flybar().inertia(); })
      .def_property_readonly("mixer_c1", [](const Helicopter& h) { return h.flybar().c1(); })
      .def_property_readonly("mixer_c2", [](const Helicopter& h) { return h.flybar().c2(); })
      .def_property_readonly("flybar_kappa2", [](const Helicopter& h) { return h.flybar().kappa2(); });
}

}  // namespace simmodheli::bindings
