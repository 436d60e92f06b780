// HelicopterParameters::validate() and keys(): every rule that a physically meaningful
// parameter set must satisfy, checked once when a model is built. The Python package
// (simmodheli.Parameters) validates through this same function, so C++ and Python refuse
// exactly the same sets.
#include <simmodheli/parameters/helicopter_parameters.hpp>

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "simmodheli/detail/python_repr.hpp"

namespace simmodheli {

namespace {

constexpr double kPi = 3.14159265358979323846;

using detail::format_value;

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

using R = HelicopterParameters::Range;
constexpr double kHalfPi = kPi / 2;
constexpr double kDeg = kPi / 180.0;

// "(0, 200] kg": the range and the unit, for messages.
std::string range_text(const HelicopterParameters::Field& f) {
  return f.range.str(f.integer != nullptr) + (f.unit[0] ? std::string(" ") + f.unit : std::string());
}

}  // namespace

std::string HelicopterParameters::Range::str(bool integer) const {
  const auto v = [integer](double x) { return integer ? std::to_string(static_cast<long long>(x)) : format_value(x); };
  return std::string(min_open ? "(" : "[") + v(min) + ", " + v(max) + (max_open ? ")" : "]");
}

const std::vector<HelicopterParameters::Field>& HelicopterParameters::fields() {
  // Declaration order of helicopter_parameters.hpp. The ranges are physical (model-scale rotorcraft up
  // to small full-size UAVs, ~500 kg), wide enough for any real airframe and narrow enough
  // that the model's arithmetic stays finite; they are not the validity of the model's
  // assumptions. Angles beyond pi/2 and lengths beyond tens of metres are refused.
  // One field a line: the table the rest of the library reads.
  // clang-format off
  static const std::vector<Field> f = {
      {"mass", &HelicopterParameters::mass, "kg", "total mass", R::above(0.0, 500.0)},
      {"Ixx", &HelicopterParameters::Ixx, "kg m^2", "roll moment of inertia about the centre of mass, body axes", R::above(0.0, 1000.0)},
      {"Iyy", &HelicopterParameters::Iyy, "kg m^2", "pitch moment of inertia", R::above(0.0, 1000.0)},
      {"Izz", &HelicopterParameters::Izz, "kg m^2", "yaw moment of inertia", R::above(0.0, 1000.0)},
      {"Ixz", &HelicopterParameters::Ixz, "kg m^2", "product of inertia, I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]]", R::closed(-1000.0, 1000.0)},
      {"gravity", &HelicopterParameters::gravity, "m/s^2", "gravitational acceleration", R::closed(0.0, 30.0)},
      {"sea_level_density", &HelicopterParameters::sea_level_density, "kg/m^3", "ISA sea-level air density", R::closed(0.1, 2.0)},
      {"sea_level_temperature", &HelicopterParameters::sea_level_temperature, "K", "ISA sea-level temperature", R::closed(180.0, 340.0)},
      {"mr_blades", &HelicopterParameters::mr_blades, "", "main rotor: number of blades (>= 2)", R::closed(2, 12)},
      {"mr_rotation", &HelicopterParameters::mr_rotation, "", "main rotor sense: +1 anticlockwise seen from above, -1 clockwise", R::closed(-1, 1)},
      {"mr_radius", &HelicopterParameters::mr_radius, "m", "main rotor radius R", R::above(0.0, 10.0)},
      {"mr_chord", &HelicopterParameters::mr_chord, "m", "main rotor blade chord c", R::above(0.0, 1.0)},
      {"mr_lift_slope", &HelicopterParameters::mr_lift_slope, "1/rad", "main rotor blade lift-curve slope a", R::above(0.0, 10.0)},
      {"mr_profile_drag", &HelicopterParameters::mr_profile_drag, "", "main rotor blade profile drag coefficient C_D0", R::closed(0.0, 0.5)},
      {"mr_twist", &HelicopterParameters::mr_twist, "rad", "main rotor linear blade twist, tip minus root", R::closed(-0.5, 0.5)},
      {"mr_omega", &HelicopterParameters::mr_omega, "rad/s", "main rotor speed Omega", R::above(0.0, 1000.0)},
      {"mr_flap_inertia", &HelicopterParameters::mr_flap_inertia, "kg m^2", "flapping inertia I_beta of one blade about the hinge", R::above(0.0, 1000.0)},
      {"mr_hinge_stiffness", &HelicopterParameters::mr_hinge_stiffness, "N m/rad", "flap spring k_beta (0 = articulated)", R::closed(0.0, 1e6)},
      {"mr_hub_x", &HelicopterParameters::mr_hub_x, "m", "main rotor hub position from the centre of mass, body x", R::closed(-5.0, 5.0)},
      {"mr_hub_y", &HelicopterParameters::mr_hub_y, "m", "main rotor hub position, body y", R::closed(-5.0, 5.0)},
      {"mr_hub_z", &HelicopterParameters::mr_hub_z, "m", "main rotor hub position, body z (negative: above the c.m.)", R::closed(-5.0, 5.0)},
      {"mr_shaft_tilt_lon", &HelicopterParameters::mr_shaft_tilt_lon, "rad",
       "main rotor shaft tilt forward (positive: the top of the shaft leans forward)", R::closed(-15 * kDeg, 15 * kDeg)},
      {"mr_shaft_tilt_lat", &HelicopterParameters::mr_shaft_tilt_lat, "rad",
       "main rotor shaft tilt sideways (positive: the top of the shaft leans to starboard)", R::closed(-15 * kDeg, 15 * kDeg)},
      {"flybar_R1", &HelicopterParameters::flybar_R1, "m", "flybar paddles' inner radius R1", R::closed(0.0, 5.0)},
      {"flybar_R2", &HelicopterParameters::flybar_R2, "m", "flybar paddles' outer radius R2", R::above(0.0, 5.0)},
      {"flybar_paddle_chord", &HelicopterParameters::flybar_paddle_chord, "m", "flybar paddle chord c_f", R::above(0.0, 0.5)},
      {"flybar_lift_slope", &HelicopterParameters::flybar_lift_slope, "1/rad", "flybar paddle lift-curve slope a_0f", R::above(0.0, 10.0)},
      {"flybar_paddle_mass", &HelicopterParameters::flybar_paddle_mass, "kg",
       "mass m_f of one paddle; I_beta_f = m_f (R1^2 + R1 R2 + R2^2)/3 + flybar_rod_inertia/2 per paddle", R::above(0.0, 10.0)},
      {"flybar_rod_inertia", &HelicopterParameters::flybar_rod_inertia, "kg m^2", "bar rod and hub inertia about the teeter axis", R::closed(0.0, 10.0)},
      {"mixer_l1", &HelicopterParameters::mixer_l1, "m",
       "mixer lever arm l1; c1 = l1/(l1+l2), the swashplate share; 0 = pure Hiller", R::closed(0.0, 1.0)},
      {"mixer_l2", &HelicopterParameters::mixer_l2, "m",
       "mixer lever arm l2; c2 = l2/(l1+l2) * mixer_flybar_arm/mixer_pitch_horn, the flybar share", R::above(0.0, 1.0)},
      {"mixer_flybar_arm", &HelicopterParameters::mixer_flybar_arm, "m", "flybar control arm l_beta_f, teeter axis to mixer link", R::above(0.0, 1.0)},
      {"mixer_pitch_horn", &HelicopterParameters::mixer_pitch_horn, "m", "blade pitch horn l_theta, feathering axis to pitch link", R::above(0.0, 1.0)},
      {"flybar_paddle_gain", &HelicopterParameters::flybar_paddle_gain, "", "paddle cyclic pitch per unit swashplate cyclic command", R::closed(0.0, 10.0)},
      {"tr_blades", &HelicopterParameters::tr_blades, "", "tail rotor: number of blades (>= 2)", R::closed(2, 12)},
      {"tr_radius", &HelicopterParameters::tr_radius, "m", "tail rotor radius", R::above(0.0, 5.0)},
      {"tr_chord", &HelicopterParameters::tr_chord, "m", "tail rotor blade chord", R::above(0.0, 0.5)},
      {"tr_lift_slope", &HelicopterParameters::tr_lift_slope, "1/rad", "tail rotor blade lift-curve slope", R::above(0.0, 10.0)},
      {"tr_profile_drag", &HelicopterParameters::tr_profile_drag, "", "tail rotor blade profile drag coefficient", R::closed(0.0, 0.5)},
      {"tr_twist", &HelicopterParameters::tr_twist, "rad", "tail rotor linear blade twist, tip minus root", R::closed(-0.5, 0.5)},
      {"tr_gear_ratio", &HelicopterParameters::tr_gear_ratio, "", "tail rotor speed / main rotor speed", R::above(0.0, 20.0)},
      {"tr_x", &HelicopterParameters::tr_x, "m", "tail rotor hub position from the centre of mass, body x", R::closed(-20.0, 20.0)},
      {"tr_y", &HelicopterParameters::tr_y, "m", "tail rotor hub position, body y", R::closed(-20.0, 20.0)},
      {"tr_z", &HelicopterParameters::tr_z, "m", "tail rotor hub position, body z", R::closed(-20.0, 20.0)},
      {"tr_cant", &HelicopterParameters::tr_cant, "rad", "tail rotor cant about body x (positive: the thrust tilts up)",
       R::closed(-30 * kDeg, 30 * kDeg)},
      {"fus_area_x", &HelicopterParameters::fus_area_x, "m^2", "fuselage frontal drag area S_x (drag coefficient included)", R::closed(0.0, 20.0)},
      {"fus_area_y", &HelicopterParameters::fus_area_y, "m^2", "fuselage side drag area S_y", R::closed(0.0, 20.0)},
      {"fus_area_z", &HelicopterParameters::fus_area_z, "m^2", "fuselage vertical drag area S_z", R::closed(0.0, 20.0)},
      {"fus_x", &HelicopterParameters::fus_x, "m", "fuselage centre of pressure from the centre of mass, body x", R::closed(-10.0, 10.0)},
      {"fus_y", &HelicopterParameters::fus_y, "m", "fuselage centre of pressure, body y", R::closed(-10.0, 10.0)},
      {"fus_z", &HelicopterParameters::fus_z, "m", "fuselage centre of pressure, body z", R::closed(-10.0, 10.0)},
      {"tp_area", &HelicopterParameters::tp_area, "m^2", "horizontal tailplane area", R::closed(0.0, 10.0)},
      {"tp_lift_slope", &HelicopterParameters::tp_lift_slope, "1/rad", "tailplane lift-curve slope", R::above(0.0, 10.0)},
      {"tp_stall_angle", &HelicopterParameters::tp_stall_angle, "rad", "tailplane stall angle of attack", R::open(0.0, kHalfPi)},
      {"tp_incidence", &HelicopterParameters::tp_incidence, "rad", "tailplane incidence", R::closed(-0.5, 0.5)},
      {"tp_x", &HelicopterParameters::tp_x, "m", "tailplane position from the centre of mass, body x", R::closed(-20.0, 20.0)},
      {"tp_y", &HelicopterParameters::tp_y, "m", "tailplane position, body y", R::closed(-20.0, 20.0)},
      {"tp_z", &HelicopterParameters::tp_z, "m", "tailplane position, body z", R::closed(-20.0, 20.0)},
      {"tp_wash_fraction", &HelicopterParameters::tp_wash_fraction, "", "fraction of the main rotor downwash at the tailplane", R::closed(0.0, 1.0)},
      {"fin_area", &HelicopterParameters::fin_area, "m^2", "vertical fin area", R::closed(0.0, 10.0)},
      {"fin_lift_slope", &HelicopterParameters::fin_lift_slope, "1/rad", "fin lift-curve slope", R::above(0.0, 10.0)},
      {"fin_stall_angle", &HelicopterParameters::fin_stall_angle, "rad", "fin stall angle of attack", R::open(0.0, kHalfPi)},
      {"fin_incidence", &HelicopterParameters::fin_incidence, "rad", "fin incidence", R::closed(-0.5, 0.5)},
      {"fin_x", &HelicopterParameters::fin_x, "m", "fin position from the centre of mass, body x", R::closed(-20.0, 20.0)},
      {"fin_y", &HelicopterParameters::fin_y, "m", "fin position, body y", R::closed(-20.0, 20.0)},
      {"fin_z", &HelicopterParameters::fin_z, "m", "fin position, body z", R::closed(-20.0, 20.0)},
      {"fin_tr_wash_fraction", &HelicopterParameters::fin_tr_wash_fraction, "", "epsilon_vf: fraction of the fin in the tail rotor wash", R::closed(0.0, 1.0)},
      {"limit_theta0", &HelicopterParameters::limit_theta0, "rad", "actuator limit +-: main collective (controller design; servo travel)", R::open(0.0, kHalfPi)},
      {"limit_theta1c", &HelicopterParameters::limit_theta1c, "rad", "actuator limit +-: cyclic theta1c (controller design; servo travel)", R::open(0.0, kHalfPi)},
      {"limit_theta1s", &HelicopterParameters::limit_theta1s, "rad", "actuator limit +-: cyclic theta1s (controller design; servo travel)", R::open(0.0, kHalfPi)},
      {"limit_theta0t", &HelicopterParameters::limit_theta0t, "rad", "actuator limit +-: tail collective (controller design; servo travel)", R::open(0.0, kHalfPi)},
      {"mr_polar_inertia", &HelicopterParameters::mr_polar_inertia, "kg m^2",
       "main rotor polar inertia about the shaft (blades, hub, bar), variable rotor speed", R::above(0.0, 1000.0)},
      {"tr_polar_inertia", &HelicopterParameters::tr_polar_inertia, "kg m^2", "tail rotor polar inertia about its shaft", R::closed(0.0, 100.0)},
      {"engine_inertia", &HelicopterParameters::engine_inertia, "kg m^2", "engine rotating parts, at engine speed", R::closed(0.0, 100.0)},
      {"engine_gear_ratio", &HelicopterParameters::engine_gear_ratio, "", "n_es: engine speed / main rotor speed", R::above(0.0, 100.0)},
      {"engine_max_power", &HelicopterParameters::engine_max_power, "W", "engine maximum power P_max (full throttle)", R::above(0.0, 1.0e6)},
      {"engine_peak_speed", &HelicopterParameters::engine_peak_speed, "rad/s", "engine speed of maximum power", R::above(0.0, 10000.0)},
      {"governor_kp", &HelicopterParameters::governor_kp, "s/rad", "governor proportional gain: throttle per rad/s of head-speed error", R::closed(0.0, 10.0)},
      {"governor_ki", &HelicopterParameters::governor_ki, "1/rad", "governor integral gain: throttle per rad of integrated error", R::above(0.0, 100.0)},
      {"governor_tracking_time", &HelicopterParameters::governor_tracking_time, "s",
       "governor anti-windup (back-calculation) time constant", R::above(0.0, 100.0)},
      {"engine_friction_torque", &HelicopterParameters::engine_friction_torque, "N m",
       "engine drag at a closed throttle (friction, pumping), Coulomb part Q_f0 at the engine shaft", R::closed(0.0, 1000.0)},
      {"engine_friction_viscous", &HelicopterParameters::engine_friction_viscous, "N m s/rad",
       "engine drag at a closed throttle, viscous part b_f at the engine shaft", R::closed(0.0, 100.0)},
      {"clutch_time_constant", &HelicopterParameters::clutch_time_constant, "s",
       "one-way clutch slip time constant tau_c: clutch torque I_e / tau_c per rad/s of slip", R::above(0.0, 10.0)},
      {"gear_x_front", &HelicopterParameters::gear_x_front, "m", "skid landing gear: body x of the front contact points", R::closed(-10.0, 10.0)},
      {"gear_x_rear", &HelicopterParameters::gear_x_rear, "m", "skid landing gear: body x of the rear contact points", R::closed(-10.0, 10.0)},
      {"gear_y", &HelicopterParameters::gear_y, "m", "skid landing gear: half track (skids at body y = +-gear_y)", R::above(0.0, 10.0)},
      {"gear_z", &HelicopterParameters::gear_z, "m", "skid landing gear: the skids' bottom below the c.g. (body z)", R::above(0.0, 10.0)},
      {"gear_stiffness", &HelicopterParameters::gear_stiffness, "N/m", "skid landing gear: normal stiffness per contact point", R::above(0.0, 1.0e8)},
      {"gear_damping", &HelicopterParameters::gear_damping, "N s/m", "skid landing gear: normal damping per contact point", R::closed(0.0, 1.0e6)},
      {"gear_friction", &HelicopterParameters::gear_friction, "", "skid landing gear: Coulomb friction coefficient", R::closed(0.0, 2.0)},
      {"gear_bristle_stiffness", &HelicopterParameters::gear_bristle_stiffness, "1/m",
       "skid landing gear: LuGre bristle stiffness per unit normal load (mu / presliding displacement)", R::above(0.0, 1.0e6)},
      {"gear_bristle_damping", &HelicopterParameters::gear_bristle_damping, "s/m",
       "skid landing gear: LuGre bristle damping per unit normal load", R::closed(0.0, 1.0e4)},
      {"gear_bristle_damping_speed", &HelicopterParameters::gear_bristle_damping_speed, "m/s",
       "skid landing gear: slip speed v_d over which the bristle damping fades, sigma1 exp(-(v/v_d)^2)",
       R::above(0.0, 1.0e3)},
      {"ground_altitude", &HelicopterParameters::ground_altitude, "m", "altitude of the flat terrain (ground option)", R::closed(-500.0, 10000.0)},
      {"servo_frequency", &HelicopterParameters::servo_frequency, "rad/s", "swashplate servos: natural frequency (servos option)", R::above(0.0, 10000.0)},
      {"servo_damping", &HelicopterParameters::servo_damping, "", "swashplate servos: damping ratio", R::above(0.0, 10.0)},
      {"servo_rate_limit", &HelicopterParameters::servo_rate_limit, "rad/s", "swashplate servos: rate limit in blade pitch", R::above(0.0, 1000.0)},
      {"tail_servo_frequency", &HelicopterParameters::tail_servo_frequency, "rad/s", "tail servo: natural frequency (servos option)", R::above(0.0, 10000.0)},
      {"tail_servo_damping", &HelicopterParameters::tail_servo_damping, "", "tail servo: damping ratio", R::above(0.0, 10.0)},
      {"tail_servo_rate_limit", &HelicopterParameters::tail_servo_rate_limit, "rad/s", "tail servo: rate limit in tail blade pitch", R::above(0.0, 1000.0)},
  };
  // clang-format on
  return f;
}

const std::vector<std::string>& HelicopterParameters::keys() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> out;
    for (const Field& f : fields()) out.emplace_back(f.key);
    return out;
  }();
  return k;
}

const HelicopterParameters::Field* HelicopterParameters::find(const std::string& key) {
  for (const Field& f : fields())
    if (key == f.key) return &f;
  return nullptr;
}

double HelicopterParameters::get(const std::string& key) const {
  const Field* f = find(key);
  if (!f) throw std::invalid_argument("HelicopterParameters: unknown key '" + key + "'");
  return f->real ? this->*(f->real) : static_cast<double>(this->*(f->integer));
}

void HelicopterParameters::set(const std::string& key, double value) {
  const Field* f = find(key);
  if (!f) throw std::invalid_argument("HelicopterParameters: unknown key '" + key + "'");
  if (f->real) {
    this->*(f->real) = value;
    return;
  }
  if (!(std::isfinite(value) && value == std::floor(value) && f->range.contains(value)))
    fail(key, value, "must be an integer in " + range_text(*f));
  this->*(f->integer) = static_cast<int>(value);
}

void HelicopterParameters::validate() const {
  // 1. Every floating-point value finite (in key order, so the first bad key is named).
  for (const Field& f : fields())
    if (f.real) finite(f.key, this->*(f.real));

  // 2. Every value inside its physical range (in key order).
  for (const Field& f : fields()) {
    const double v = f.real ? this->*(f.real) : static_cast<double>(this->*(f.integer));
    if (!f.range.contains(v)) {
      const std::string rule = "must lie in its physical range " + range_text(f);
      if (f.real)
        fail(f.key, v, rule);
      else
        fail(f.key, this->*(f.integer), rule);
    }
  }
  if (mr_rotation == 0)
    fail("mr_rotation", mr_rotation, "must be +1 (anticlockwise seen from above) or -1 (clockwise)");

  // 3. Rules between fields. Rigid body: a physically realisable inertia tensor.
  // I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]] is positive definite iff the diagonal is
  // positive and the x-z block has a positive determinant.
  if (!(Ixx * Izz - Ixz * Ixz > 0.0))
    fail("Ixz", Ixz,
         "the inertia tensor [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]] is not positive "
         "definite (needs Ixz^2 < Ixx*Izz = " +
             format_value(Ixx * Izz) + ")");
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
      fail("Ixz", Ixz,
           "the principal moments of inertia (" + format_value(i_min) + ", " + format_value(Iyy) + ", " +
               format_value(i_max) + ") violate the triangle inequality");
  }
  // Rotor geometry: the blade chord within the radius, the paddles within the rotor.
  if (!(mr_chord < mr_radius))
    fail("mr_chord", mr_chord, "the blade chord must be smaller than mr_radius = " + format_value(mr_radius));
  if (!(tr_chord < tr_radius))
    fail("tr_chord", tr_chord, "the blade chord must be smaller than tr_radius = " + format_value(tr_radius));
  if (!(flybar_R1 < flybar_R2))
    fail("flybar_R1", flybar_R1,
         "the paddles' inner radius must be smaller than flybar_R2 = " + format_value(flybar_R2));
  if (!(flybar_R2 <= mr_radius))
    fail("flybar_R2", flybar_R2,
         "the paddles must not reach beyond the main rotor radius mr_radius = " + format_value(mr_radius));
  // Landing gear: the skids have a length.
  if (!(gear_x_rear < gear_x_front))
    fail("gear_x_rear", gear_x_rear,
         "the rear contact points must lie behind the front ones, gear_x_front = " + format_value(gear_x_front));
}

}  // namespace simmodheli
