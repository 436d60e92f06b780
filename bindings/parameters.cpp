// Bindings of simmodheli::HelicopterParameters: every field read-write with its unit,
// validate(), keys(), units(), as_dict() and from_dict().
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/parameters.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

namespace {

using P = HelicopterParameters;

struct Field {
  const char* key;
  std::variant<double P::*, int P::*> member;
  const char* unit;  // "" for dimensionless
  const char* doc;
};

// Declaration order of parameters.hpp (checked against HelicopterParameters::keys() at import).
const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"mass", &P::mass, "kg", "total mass"},
      {"Ixx", &P::Ixx, "kg m^2", "roll moment of inertia about the centre of mass, body axes"},
      {"Iyy", &P::Iyy, "kg m^2", "pitch moment of inertia"},
      {"Izz", &P::Izz, "kg m^2", "yaw moment of inertia"},
      {"Ixz", &P::Ixz, "kg m^2", "product of inertia, I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]]"},
      {"gravity", &P::gravity, "m/s^2", "gravitational acceleration"},
      {"sea_level_density", &P::sea_level_density, "kg/m^3", "ISA sea-level air density"},
      {"sea_level_temperature", &P::sea_level_temperature, "K", "ISA sea-level temperature"},
      {"mr_blades", &P::mr_blades, "", "main rotor: number of blades (>= 2)"},
      {"mr_rotation", &P::mr_rotation, "", "main rotor sense: +1 anticlockwise seen from above, -1 clockwise"},
      {"mr_radius", &P::mr_radius, "m", "main rotor radius R"},
      {"mr_chord", &P::mr_chord, "m", "main rotor blade chord c"},
      {"mr_lift_slope", &P::mr_lift_slope, "1/rad", "main rotor blade lift-curve slope a"},
      {"mr_profile_drag", &P::mr_profile_drag, "", "main rotor blade profile drag coefficient C_D0"},
      {"mr_twist", &P::mr_twist, "rad", "main rotor linear blade twist, tip minus root"},
      {"mr_omega", &P::mr_omega, "rad/s", "main rotor speed Omega"},
      {"mr_flap_inertia", &P::mr_flap_inertia, "kg m^2", "flapping inertia I_beta of one blade about the hinge"},
      {"mr_hinge_stiffness", &P::mr_hinge_stiffness, "N m/rad", "flap spring k_beta (0 = articulated)"},
      {"mr_hub_x", &P::mr_hub_x, "m", "main rotor hub position from the centre of mass, body x"},
      {"mr_hub_y", &P::mr_hub_y, "m", "main rotor hub position, body y"},
      {"mr_hub_z", &P::mr_hub_z, "m", "main rotor hub position, body z (negative: above the c.m.)"},
      {"flybar_R1", &P::flybar_R1, "m", "flybar paddles' inner radius R1"},
      {"flybar_R2", &P::flybar_R2, "m", "flybar paddles' outer radius R2"},
      {"flybar_paddle_chord", &P::flybar_paddle_chord, "m", "flybar paddle chord c_f"},
      {"flybar_lift_slope", &P::flybar_lift_slope, "1/rad", "flybar paddle lift-curve slope a_0f"},
      {"flybar_paddle_mass", &P::flybar_paddle_mass, "kg",
       "mass m_f of one paddle; I_beta_f = 2 m_f (R1^2 + R1 R2 + R2^2)/3 + flybar_rod_inertia"},
      {"flybar_rod_inertia", &P::flybar_rod_inertia, "kg m^2", "bar rod and hub inertia about the teeter axis"},
      {"mixer_l1", &P::mixer_l1, "m",
       "mixer lever arm, swashplate side; c1 = l1/(l1+l2); 0 = pure Hiller"},
      {"mixer_l2", &P::mixer_l2, "m",
       "mixer lever arm, flybar side; c2 = l2/(l1+l2) * mixer_flybar_arm/mixer_pitch_horn"},
      {"mixer_flybar_arm", &P::mixer_flybar_arm, "m", "flybar control arm l_beta_f, teeter axis to mixer link"},
      {"mixer_pitch_horn", &P::mixer_pitch_horn, "m", "blade pitch horn l_theta, feathering axis to pitch link"},
      {"flybar_paddle_gain", &P::flybar_paddle_gain, "", "paddle cyclic pitch per unit swashplate cyclic command"},
      {"tr_blades", &P::tr_blades, "", "tail rotor: number of blades (>= 2)"},
      {"tr_radius", &P::tr_radius, "m", "tail rotor radius"},
      {"tr_chord", &P::tr_chord, "m", "tail rotor blade chord"},
      {"tr_lift_slope", &P::tr_lift_slope, "1/rad", "tail rotor blade lift-curve slope"},
      {"tr_profile_drag", &P::tr_profile_drag, "", "tail rotor blade profile drag coefficient"},
      {"tr_twist", &P::tr_twist, "rad", "tail rotor linear blade twist, tip minus root"},
      {"tr_gear_ratio", &P::tr_gear_ratio, "", "tail rotor speed / main rotor speed"},
      {"tr_x", &P::tr_x, "m", "tail rotor hub position from the centre of mass, body x"},
      {"tr_y", &P::tr_y, "m", "tail rotor hub position, body y"},
      {"tr_z", &P::tr_z, "m", "tail rotor hub position, body z"},
      {"fus_area_x", &P::fus_area_x, "m^2", "fuselage frontal drag area S_x (drag coefficient included)"},
      {"fus_area_y", &P::fus_area_y, "m^2", "fuselage side drag area S_y"},
      {"fus_area_z", &P::fus_area_z, "m^2", "fuselage vertical drag area S_z"},
      {"fus_x", &P::fus_x, "m", "fuselage centre of pressure from the centre of mass, body x"},
      {"fus_y", &P::fus_y, "m", "fuselage centre of pressure, body y"},
      {"fus_z", &P::fus_z, "m", "fuselage centre of pressure, body z"},
      {"tp_area", &P::tp_area, "m^2", "horizontal tailplane area"},
      {"tp_lift_slope", &P::tp_lift_slope, "1/rad", "tailplane lift-curve slope"},
      {"tp_stall_angle", &P::tp_stall_angle, "rad", "tailplane stall angle of attack"},
      {"tp_incidence", &P::tp_incidence, "rad", "tailplane incidence"},
      {"tp_x", &P::tp_x, "m", "tailplane position from the centre of mass, body x"},
      {"tp_y", &P::tp_y, "m", "tailplane position, body y"},
      {"tp_z", &P::tp_z, "m", "tailplane position, body z"},
      {"tp_wash_fraction", &P::tp_wash_fraction, "", "fraction of the main rotor downwash at the tailplane"},
      {"fin_area", &P::fin_area, "m^2", "vertical fin area"},
      {"fin_lift_slope", &P::fin_lift_slope, "1/rad", "fin lift-curve slope"},
      {"fin_stall_angle", &P::fin_stall_angle, "rad", "fin stall angle of attack"},
      {"fin_incidence", &P::fin_incidence, "rad", "fin incidence"},
      {"fin_x", &P::fin_x, "m", "fin position from the centre of mass, body x"},
      {"fin_y", &P::fin_y, "m", "fin position, body y"},
      {"fin_z", &P::fin_z, "m", "fin position, body z"},
      {"fin_tr_wash_fraction", &P::fin_tr_wash_fraction, "", "epsilon_vf: fraction of the fin in the tail rotor wash"},
  };
  return f;
}

const Field* find_field(const std::string& key) {
  for (const auto& f : fields())
    if (key == f.key) return &f;
  return nullptr;
}

std::string py_repr(const py::handle& h) { return py::repr(h).cast<std::string>(); }

void set_from_python(P& p, const Field& f, const py::handle& value) {
  const bool is_bool = py::isinstance<py::bool_>(value);
  if (auto m = std::get_if<int P::*>(&f.member)) {
    if (!is_bool && py::isinstance<py::int_>(value)) {
      const long long v = value.cast<long long>();
      if (v < INT32_MIN || v > INT32_MAX)
        throw py::value_error(std::string("HelicopterParameters: ") + f.key + " = " + py_repr(value) +
                              " is invalid: out of the integer range");
      p.*(*m) = static_cast<int>(v);
      return;
    }
    if (!is_bool && py::isinstance<py::float_>(value)) {
      const double v = value.cast<double>();
      if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 2147483647.0) {
        p.*(*m) = static_cast<int>(v);
        return;
      }
    }
    throw py::value_error(std::string("HelicopterParameters: ") + f.key + " = " + py_repr(value) +
                          " is invalid: must be an integer");
  }
  auto m = std::get<double P::*>(f.member);
  if (!is_bool && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
    p.*m = value.cast<double>();
    return;
  }
  // numpy scalars and other objects with __float__ (but never strings or bools)
  if (!is_bool && !py::isinstance<py::str>(value) && py::hasattr(value, "__float__")) {
    p.*m = py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
    return;
  }
  throw py::value_error(std::string("HelicopterParameters: ") + f.key + " = " + py_repr(value) +
                        " is invalid: must be a real number");
}

py::dict as_dict(const P& p) {
  py::dict d;
  for (const auto& f : fields()) {
    if (auto m = std::get_if<int P::*>(&f.member))
      d[f.key] = p.*(*m);
    else
      d[f.key] = p.*std::get<double P::*>(f.member);
  }
  return d;
}

P from_dict(const py::dict& d, bool validate) {
  P p;
  for (const auto& item : d) {
    const std::string key = py::str(item.first).cast<std::string>();
    const Field* f = find_field(key);
    if (!f)
      throw py::value_error("HelicopterParameters: unknown key '" + key +
                            "' (HelicopterParameters.keys() lists the valid ones)");
    set_from_python(p, *f, item.second);
  }
  if (validate) p.validate();
  return p;
}

}  // namespace

void bind_parameters(py::module_& m) {
  // The binding table must list exactly the struct's keys, in order.
  {
    const auto& keys = P::keys();
    bool same = keys.size() == fields().size();
    for (std::size_t i = 0; same && i < keys.size(); ++i) same = keys[i] == fields()[i].key;
    if (!same) throw std::logic_error("bind_parameters: field table out of sync with HelicopterParameters::keys()");
  }

  py::class_<P> cls(m, "HelicopterParameters",
                    "The physical parameters of a helicopter (SI units, radians), the C++ struct "
                    "simmodheli::HelicopterParameters. Defaults are the MIT X-Cell 60 values; the "
                    "Python class simmodheli.Parameters is the immutable, validated, documented "
                    "interface (presets, TOML files). Mixer: blade cyclic pitch theta1 = c1*sigma + "
                    "c2*(flybar flapping rotated 90 deg), c1 = l1/(l1+l2), c2 = l2/(l1+l2) * "
                    "mixer_flybar_arm/mixer_pitch_horn; mixer_l1 = 0 is a pure Hiller system.");
  cls.def(py::init<>(), "Default parameters (the X-Cell 60 values of parameters.hpp).");
  for (const auto& f : fields()) {
    const std::string doc = std::string(f.doc) + (f.unit[0] ? std::string(" [") + f.unit + "]" : std::string(" [-]"));
    std::visit([&](auto member) { cls.def_readwrite(f.key, member, doc.c_str()); }, f.member);
  }
  cls.def("validate", &P::validate,
          "Raise ValueError 'HelicopterParameters: <key> = <value> is invalid: <rule>' for the "
          "first bad value.")
      .def_static("keys", &P::keys, "The keys (field names) in declaration order.")
      .def_static(
          "units",
          []() {
            py::dict d;
            for (const auto& f : fields()) d[f.key] = f.unit;
            return d;
          },
          "Dict key -> unit string ('' for dimensionless).")
      .def_static(
          "int_keys",
          []() {
            std::vector<std::string> k;
            for (const auto& f : fields())
              if (std::holds_alternative<int P::*>(f.member)) k.push_back(f.key);
            return k;
          },
          "The keys of the integer fields.")
      .def("as_dict", &as_dict, "Dict key -> value, in key order.")
      .def_static("from_dict", &from_dict, "values"_a, "validate"_a = true,
                  "Build from a dict of (some of the) keys over the defaults. Raises ValueError for "
                  "an unknown key, a non-integer for an integer field, a non-number, and (with "
                  "validate=True) any value that validate() refuses.")
      .def("__eq__", [](const P& a, const P& b) { return as_dict(a).equal(as_dict(b)); })
      .def("__repr__", [](const P& p) {
        std::string s = "HelicopterParameters(";
        bool first = true;
        for (const auto& item : as_dict(p)) {
          if (!first) s += ", ";
          first = false;
          s += py::str(item.first).cast<std::string>() + "=" + py_repr(item.second);
        }
        return s + ")";
      })
      .def(py::pickle([](const P& p) { return as_dict(p); },
                      [](const py::dict& d) { return from_dict(d, false); }));
}

}  // namespace simmodheli::bindings
