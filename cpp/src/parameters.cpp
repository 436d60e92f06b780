// HelicopterParameters::validate() and keys(): every rule that a physically meaningful
// parameter set must satisfy, checked once when a model is built. The Python package
// (simmodheli.Parameters) validates through this same function, so C++ and Python refuse
// exactly the same sets.
#include <simmodheli/parameters.hpp>

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace simmodheli {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The shortest representation that reads back to the same double, spelled as Python's
// repr(float) spells it ("8.2", "-1.0", "0.0001", "1e-05", "nan", "inf"), so that C++ and
// Python messages agree.
std::string format_value(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  if (res.ec != std::errc()) return std::to_string(v);
  const std::string sci(buf, res.ptr);  // [-]d[.ddd]e(+|-)xx
  const std::size_t e = sci.find('e');
  const bool neg = sci[0] == '-';
  std::string digits;
  for (std::size_t i = neg ? 1 : 0; i < e; ++i)
    if (sci[i] != '.') digits += sci[i];
  const int exp10 = std::stoi(sci.substr(e + 1));
  std::string out = neg ? "-" : "";
  if (exp10 < -4 || exp10 >= 16) {  // scientific, as Python: 1e-05, 1.5e+16
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    const int a = std::abs(exp10);
    out += std::string("e") + (exp10 < 0 ? "-" : "+") + (a < 10 ? "0" : "") + std::to_string(a);
  } else if (exp10 < 0) {  // 0.000ddd
    out += "0." + std::string(static_cast<std::size_t>(-exp10 - 1), '0') + digits;
  } else {  // ddd.ddd, at least one decimal
    const std::size_t point = static_cast<std::size_t>(exp10) + 1;
    if (digits.size() <= point)
      out += digits + std::string(point - digits.size(), '0') + ".0";
    else
      out += digits.substr(0, point) + "." + digits.substr(point);
  }
  return out;
}

[[noreturn]] void fail_text(const std::string& key, const std::string& value, const std::string& rule) {
  throw std::invalid_argument("HelicopterParameters: " + key + " = " + value + " is invalid: " + rule);
}
[[noreturn]] void fail(const std::string& key, double value, const std::string& rule) {
  fail_text(key, format_value(value), rule);
}
[[noreturn]] void fail(const std::string& key, int value, const std::string& rule) {
  fail_text(key, std::to_string(value), rule);
}

void finite(const char* key, double v) {
  if (!std::isfinite(v)) fail(key, v, "must be a finite number");
}
void positive(const char* key, double v) {
  if (!(v > 0.0)) fail(key, v, "must be positive (> 0)");
}
void non_negative(const char* key, double v) {
  if (!(v >= 0.0)) fail(key, v, "must not be negative (>= 0)");
}
void fraction(const char* key, double v) {
  if (!(v >= 0.0 && v <= 1.0)) fail(key, v, "must lie in [0, 1]");
}
void stall_angle(const char* key, double v) {
  if (!(v > 0.0 && v < kPi / 2)) fail(key, v, "must lie in (0, pi/2) rad");
}
void twist(const char* key, double v) {
  if (!(std::abs(v) <= 0.5)) fail(key, v, "its magnitude must not exceed 0.5 rad");
}
void blades(const char* key, int n) {
  if (n < 2) fail(key, n, "a rotor needs at least 2 blades");
}

}  // namespace

const std::vector<std::string>& HelicopterParameters::keys() {
  static const std::vector<std::string> k = {
      "mass", "Ixx", "Iyy", "Izz", "Ixz", "gravity",
      "sea_level_density", "sea_level_temperature",
      "mr_blades", "mr_rotation", "mr_radius", "mr_chord", "mr_lift_slope", "mr_profile_drag",
      "mr_twist", "mr_omega", "mr_flap_inertia", "mr_hinge_stiffness", "mr_hub_x", "mr_hub_y",
      "mr_hub_z",
      "flybar_R1", "flybar_R2", "flybar_paddle_chord", "flybar_lift_slope", "flybar_paddle_mass",
      "flybar_rod_inertia", "mixer_l1", "mixer_l2", "mixer_flybar_arm", "mixer_pitch_horn",
      "flybar_paddle_gain",
      "tr_blades", "tr_radius", "tr_chord", "tr_lift_slope", "tr_profile_drag", "tr_twist",
      "tr_gear_ratio", "tr_x", "tr_y", "tr_z",
      "fus_area_x", "fus_area_y", "fus_area_z", "fus_x", "fus_y", "fus_z",
      "tp_area", "tp_lift_slope", "tp_stall_angle", "tp_incidence", "tp_x", "tp_y", "tp_z",
      "tp_wash_fraction",
      "fin_area", "fin_lift_slope", "fin_stall_angle", "fin_incidence", "fin_x", "fin_y", "fin_z",
      "fin_tr_wash_fraction",
  };
  return k;
}

void HelicopterParameters::validate() const {
  // 1. Every floating-point value finite (in key order, so the first bad key is named).
  const std::pair<const char*, double> reals[] = {
      {"mass", mass}, {"Ixx", Ixx}, {"Iyy", Iyy}, {"Izz", Izz}, {"Ixz", Ixz}, {"gravity", gravity},
      {"sea_level_density", sea_level_density}, {"sea_level_temperature", sea_level_temperature},
      {"mr_radius", mr_radius}, {"mr_chord", mr_chord}, {"mr_lift_slope", mr_lift_slope},
      {"mr_profile_drag", mr_profile_drag}, {"mr_twist", mr_twist}, {"mr_omega", mr_omega},
      {"mr_flap_inertia", mr_flap_inertia}, {"mr_hinge_stiffness", mr_hinge_stiffness},
      {"mr_hub_x", mr_hub_x}, {"mr_hub_y", mr_hub_y}, {"mr_hub_z", mr_hub_z},
      {"flybar_R1", flybar_R1}, {"flybar_R2", flybar_R2}, {"flybar_paddle_chord", flybar_paddle_chord},
      {"flybar_lift_slope", flybar_lift_slope}, {"flybar_paddle_mass", flybar_paddle_mass},
      {"flybar_rod_inertia", flybar_rod_inertia}, {"mixer_l1", mixer_l1}, {"mixer_l2", mixer_l2},
      {"mixer_flybar_arm", mixer_flybar_arm}, {"mixer_pitch_horn", mixer_pitch_horn},
      {"flybar_paddle_gain", flybar_paddle_gain},
      {"tr_radius", tr_radius}, {"tr_chord", tr_chord}, {"tr_lift_slope", tr_lift_slope},
      {"tr_profile_drag", tr_profile_drag}, {"tr_twist", tr_twist}, {"tr_gear_ratio", tr_gear_ratio},
      {"tr_x", tr_x}, {"tr_y", tr_y}, {"tr_z", tr_z},
      {"fus_area_x", fus_area_x}, {"fus_area_y", fus_area_y}, {"fus_area_z", fus_area_z},
      {"fus_x", fus_x}, {"fus_y", fus_y}, {"fus_z", fus_z},
      {"tp_area", tp_area}, {"tp_lift_slope", tp_lift_slope}, {"tp_stall_angle", tp_stall_angle},
      {"tp_incidence", tp_incidence}, {"tp_x", tp_x}, {"tp_y", tp_y}, {"tp_z", tp_z},
      {"tp_wash_fraction", tp_wash_fraction},
      {"fin_area", fin_area}, {"fin_lift_slope", fin_lift_slope},
      {"fin_stall_angle", fin_stall_angle}, {"fin_incidence", fin_incidence}, {"fin_x", fin_x},
      {"fin_y", fin_y}, {"fin_z", fin_z}, {"fin_tr_wash_fraction", fin_tr_wash_fraction},
  };
  for (const auto& [key, v] : reals) finite(key, v);

  // 2. Rigid body: mass and a physically realisable inertia tensor.
  positive("mass", mass);
  positive("Ixx", Ixx);
  positive("Iyy", Iyy);
  positive("Izz", Izz);
  // I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]] is positive definite iff the diagonal is
  // positive and the x-z block has a positive determinant.
  if (!(Ixx * Izz - Ixz * Ixz > 0.0))
    fail("Ixz", Ixz, "the inertia tensor [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]] is not positive "
                     "definite (needs Ixz^2 < Ixx*Izz = " + format_value(Ixx * Izz) + ")");
  // Triangle inequality of a real body: each moment <= the sum of the other two, both for
  // the diagonal moments and the principal moments (a small relative tolerance admits the
  // equality of a flat body).
  const double tol = 1e-12 * (Ixx + Iyy + Izz);
  if (Ixx > Iyy + Izz + tol) fail("Ixx", Ixx, "violates the triangle inequality Ixx <= Iyy + Izz");
  if (Iyy > Ixx + Izz + tol) fail("Iyy", Iyy, "violates the triangle inequality Iyy <= Ixx + Izz");
  if (Izz > Ixx + Iyy + tol) fail("Izz", Izz, "violates the triangle inequality Izz <= Ixx + Iyy");
  {
    const double mean = 0.5 * (Ixx + Izz), half = std::hypot(0.5 * (Ixx - Izz), Ixz);
    const double i_max = mean + half, i_min = mean - half;  // principal moments of the x-z block
    if (i_max > Iyy + i_min + tol)
      fail("Ixz", Ixz, "the principal moments of inertia (" + format_value(i_min) + ", " +
                           format_value(Iyy) + ", " + format_value(i_max) +
                           ") violate the triangle inequality");
  }
  non_negative("gravity", gravity);

  // 3. Atmosphere.
  positive("sea_level_density", sea_level_density);
  positive("sea_level_temperature", sea_level_temperature);

  // 4. Main rotor.
  blades("mr_blades", mr_blades);
  if (mr_rotation != 1 && mr_rotation != -1)
    fail("mr_rotation", mr_rotation, "must be +1 (anticlockwise seen from above) or -1 (clockwise)");
  positive("mr_radius", mr_radius);
  positive("mr_chord", mr_chord);
  positive("mr_lift_slope", mr_lift_slope);
  non_negative("mr_profile_drag", mr_profile_drag);
  twist("mr_twist", mr_twist);
  positive("mr_omega", mr_omega);
  positive("mr_flap_inertia", mr_flap_inertia);
  non_negative("mr_hinge_stiffness", mr_hinge_stiffness);

  // 5. Flybar and mixer.
  non_negative("flybar_R1", flybar_R1);
  if (!(flybar_R1 < flybar_R2))
    fail("flybar_R1", flybar_R1, "the paddles' inner radius must be smaller than flybar_R2 = " +
                                     format_value(flybar_R2));
  if (!(flybar_R2 <= mr_radius))
    fail("flybar_R2", flybar_R2, "the paddles must not reach beyond the main rotor radius mr_radius = " +
                                     format_value(mr_radius));
  positive("flybar_paddle_chord", flybar_paddle_chord);
  positive("flybar_lift_slope", flybar_lift_slope);
  positive("flybar_paddle_mass", flybar_paddle_mass);
  non_negative("flybar_rod_inertia", flybar_rod_inertia);
  non_negative("mixer_l1", mixer_l1);
  positive("mixer_l2", mixer_l2);
  positive("mixer_flybar_arm", mixer_flybar_arm);
  positive("mixer_pitch_horn", mixer_pitch_horn);

  // 6. Tail rotor.
  blades("tr_blades", tr_blades);
  positive("tr_radius", tr_radius);
  positive("tr_chord", tr_chord);
  positive("tr_lift_slope", tr_lift_slope);
  non_negative("tr_profile_drag", tr_profile_drag);
  twist("tr_twist", tr_twist);
  positive("tr_gear_ratio", tr_gear_ratio);

  // 7. Fuselage, tailplane, fin.
  non_negative("fus_area_x", fus_area_x);
  non_negative("fus_area_y", fus_area_y);
  non_negative("fus_area_z", fus_area_z);
  non_negative("tp_area", tp_area);
  positive("tp_lift_slope", tp_lift_slope);
  stall_angle("tp_stall_angle", tp_stall_angle);
  fraction("tp_wash_fraction", tp_wash_fraction);
  non_negative("fin_area", fin_area);
  positive("fin_lift_slope", fin_lift_slope);
  stall_angle("fin_stall_angle", fin_stall_angle);
  fraction("fin_tr_wash_fraction", fin_tr_wash_fraction);
}

}  // namespace simmodheli
