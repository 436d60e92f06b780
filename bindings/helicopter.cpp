// Bindings of the assembled helicopter model (eqs. 1-24).
#include <limits>
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/errors.hpp>
#include <simmodheli/model/helicopter.hpp>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {
py::dict loads_dict(const Loads<double>& l) { return py::dict("force"_a = l.force, "moment"_a = l.moment); }
}  // namespace

void bind_helicopter(py::module_& m) {
  py::enum_<FlappingModel>(m, "FlappingModel")
      .value("dynamic", FlappingModel::Dynamic)
      .value("quasi_steady", FlappingModel::QuasiSteady);
  py::enum_<FlybarModel>(m, "FlybarModel")
      .value("second_order", FlybarModel::SecondOrder)
      .value("first_order", FlybarModel::FirstOrder)
      .value("none", FlybarModel::None);
  py::enum_<RotorSpeedModel>(m, "RotorSpeedModel")
      .value("constant", RotorSpeedModel::Constant, "Omega = mr_omega (the paper's model)")
      .value("governed", RotorSpeedModel::Governed, "states omega, governor_integral; the governor holds mr_omega")
      .value("throttle", RotorSpeedModel::Throttle, "state omega and a fifth input throttle (no governor)")
      .value("free", RotorSpeedModel::Free, "state omega; the engine disengaged (freewheel, autorotation)");
  py::class_<Helicopter, std::shared_ptr<Helicopter>>(m, "HelicopterModel",
                                                       "The stateless C++ helicopter model.")
      .def(py::init([](const HelicopterParameters& p, FlappingModel f, FlybarModel b, RotorSpeedModel rs,
                       bool ground, bool servos) {
             ModelOptions o;
             o.flapping = f;
             o.flybar = b;
             o.rotor_speed = rs;
             o.ground = ground;
             o.servos = servos;
             return std::make_shared<Helicopter>(p, o);
           }),
           "params"_a, "flapping"_a = FlappingModel::Dynamic, "flybar"_a = FlybarModel::SecondOrder,
           "rotor_speed"_a = RotorSpeedModel::Constant, "ground"_a = false, "servos"_a = false,
           "params: HelicopterParameters; flapping: dynamic or quasi_steady; flybar: second_order, "
           "first_order or none; rotor_speed: constant, governed, throttle or free; ground: the skid "
           "landing gear on flat terrain at ground_altitude and ground effect on the main rotor; servos: each "
           "blade-pitch input through a rate- and position-limited second-order servo (8 states).")
      // Pickled as its construction arguments (the model is stateless).
      .def(py::pickle(
          [](const Helicopter& h) {
            return py::make_tuple(h.parameters(), h.options().flapping, h.options().flybar,
                                  h.options().rotor_speed, h.options().ground, h.options().servos);
          },
          [](const py::tuple& t) {
            if (t.size() != 6) throw std::invalid_argument("HelicopterModel: bad pickled state");
            ModelOptions o;
            o.flapping = t[1].cast<FlappingModel>();
            o.flybar = t[2].cast<FlybarModel>();
            o.rotor_speed = t[3].cast<RotorSpeedModel>();
            o.ground = t[4].cast<bool>();
            o.servos = t[5].cast<bool>();
            return std::make_shared<Helicopter>(t[0].cast<HelicopterParameters>(), o);
          }))
      .def_property_readonly("n_states", &Helicopter::n_states)
      .def_property_readonly("n_inputs", &Helicopter::n_inputs)
      .def_property_readonly("rotor_speed_offset", &Helicopter::rotor_speed_offset,
                             "Index of the state omega (variable rotor speed).")
      .def_property_readonly("drivetrain_inertia",
                             [](const Helicopter& h) { return h.drivetrain().effective_inertia(); },
                             "I_eff: the drivetrain inertia reflected to the main shaft [kg m^2].")
      .def_property_readonly("ground", [](const Helicopter& h) { return h.options().ground; },
                             "Whether the model has the ground (landing gear, ground effect).")
      .def_property_readonly("servos", [](const Helicopter& h) { return h.options().servos; },
                             "Whether the blade-pitch inputs go through servos (8 states).")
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
          [](const Helicopter& h, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
             std::optional<Eigen::Vector3d> wind_ned) {
            Eigen::VectorXd d(h.n_states());
            h.derivatives(x, u, d, wind_ned ? &*wind_ned : nullptr);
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
      .def("main_rotor_lock_number", [](const Helicopter& h, double rho) { return h.main_rotor().lock_number(rho); },
           "rho"_a, "gamma = rho c a R^4 / I_beta.")
      .def("flybar_lock_number", [](const Helicopter& h, double rho) { return h.flybar().lock_number(rho); },
           "rho"_a, "Eq. (23): gamma_f = rho c_f a_0f (R2^4 - R1^4) / I_beta_f, I_beta_f the flapping inertia per paddle.")
      .def_property_readonly("flybar_inertia", [](const Helicopter& h) { return h.flybar().inertia(); })
      .def_property_readonly("mixer_c1", [](const Helicopter& h) { return h.flybar().c1(); })
      .def_property_readonly("mixer_c2", [](const Helicopter& h) { return h.flybar().c2(); })
      .def_property_readonly("flybar_kappa2", [](const Helicopter& h) { return h.flybar().kappa2(); });
}

}  // namespace simmodheli::bindings
