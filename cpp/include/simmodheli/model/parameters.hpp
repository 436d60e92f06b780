#pragma once
// The physical parameters of a helicopter, SI units and radians. A plain struct:
// the model (Helicopter) is built from it once and is then stateless.
// validate() refuses every bad value with std::invalid_argument naming the key and value.
// Names are the keys of the TOML preset files (python/simmodheli/presets/*.toml).
#include <string>
#include <vector>

namespace simmodheli {

struct HelicopterParameters {
  // --- rigid body (eq. 1) ---
  double mass = 8.2;         ///< [kg]
  double Ixx = 0.18;         ///< [kg m^2] about the centre of mass, body axes
  double Iyy = 0.34;         ///< [kg m^2]
  double Izz = 0.28;         ///< [kg m^2]
  double Ixz = 0.0;          ///< [kg m^2] product of inertia, I = [[Ixx,0,-Ixz],[0,Iyy,0],[-Ixz,0,Izz]]
  double gravity = 9.80665;  ///< [m/s^2]

  // --- atmosphere (ISA troposphere) ---
  double sea_level_density = 1.225;       ///< [kg/m^3]
  double sea_level_temperature = 288.15;  ///< [K]

  // --- main rotor ---
  int mr_blades = 2;                 ///< number of blades n >= 2
  int mr_rotation = 1;               ///< +1 anticlockwise seen from above, -1 clockwise
  double mr_radius = 0.775;          ///< R [m]
  double mr_chord = 0.058;           ///< c [m]
  double mr_lift_slope = 5.5;        ///< a [1/rad]
  double mr_profile_drag = 0.024;    ///< C_D0
  double mr_twist = 0.0;             ///< linear twist, tip minus root [rad]
  double mr_omega = 167.0;           ///< Omega [rad/s]
  double mr_flap_inertia = 0.038;    ///< I_beta [kg m^2], one blade about the hinge
  double mr_hinge_stiffness = 54.0;  ///< k_beta [N m/rad], 0 = articulated
  double mr_hub_x = 0.0;             ///< hub position from the centre of mass, body axes [m]
  double mr_hub_y = 0.0;
  double mr_hub_z = -0.235;        ///< negative: hub above the centre of mass
  double mr_shaft_tilt_lon = 0.0;  ///< shaft tilt forward [rad] (positive: the top of the shaft leans forward)
  double mr_shaft_tilt_lat = 0.0;  ///< shaft tilt sideways [rad] (positive: the top leans to starboard)

  // --- stabilizing bar (flybar) and Bell-Hiller mixer (Fig. 5) ---
  double flybar_R1 = 0.23;            ///< inner radius of the paddles [m]
  double flybar_R2 = 0.37;            ///< outer radius of the paddles [m]
  double flybar_paddle_chord = 0.06;  ///< c_f [m]
  double flybar_lift_slope = 3.0;     ///< a_0f [1/rad]
  double flybar_paddle_mass = 0.03;   ///< m_f [kg], one paddle
  double flybar_rod_inertia = 0.0;    ///< inertia of the whole bar rod and hub about the teeter axis [kg m^2]
  double mixer_l1 = 0.02;             ///< mixer lever arm l1 [m]: c1 = l1/(l1+l2), the swashplate's share
  double mixer_l2 = 0.02;             ///< mixer lever arm l2 [m]: l2/(l1+l2), the flybar's share
  double mixer_flybar_arm = 0.02;     ///< l_beta_f: flybar control arm, teeter axis to the mixer link [m]
  double mixer_pitch_horn = 0.02;     ///< l_theta: blade pitch horn, feathering axis to the pitch link [m]
  double flybar_paddle_gain = 1.0;    ///< paddle cyclic pitch per unit swashplate cyclic command

  // --- tail rotor ---
  int tr_blades = 2;
  double tr_radius = 0.13;     ///< [m]
  double tr_chord = 0.029;     ///< [m]
  double tr_lift_slope = 5.0;  ///< [1/rad]
  double tr_profile_drag = 0.024;
  double tr_twist = 0.0;        ///< [rad]
  double tr_gear_ratio = 4.66;  ///< tail / main rotor speed
  double tr_x = -0.91;          ///< hub position from the centre of mass [m]
  double tr_y = 0.0;
  double tr_z = -0.08;
  double tr_cant = 0.0;  ///< tail rotor cant about body x [rad] (positive: the thrust tilts up)

  // --- fuselage ---
  double fus_area_x = 0.1;   ///< frontal drag area S_x [m^2] (drag coefficient included)
  double fus_area_y = 0.22;  ///< side drag area S_y [m^2]
  double fus_area_z = 0.15;  ///< vertical drag area S_z [m^2]
  double fus_x = 0.0;        ///< centre of pressure from the centre of mass [m]
  double fus_y = 0.0;
  double fus_z = 0.0;

  // --- horizontal tailplane ---
  double tp_area = 0.01;         ///< [m^2]
  double tp_lift_slope = 3.0;    ///< [1/rad]
  double tp_stall_angle = 0.35;  ///< [rad]
  double tp_incidence = 0.0;     ///< [rad]
  double tp_x = -0.71;           ///< [m]
  double tp_y = 0.0;
  double tp_z = 0.0;
  double tp_wash_fraction = 0.0;  ///< fraction of the main rotor downwash at the tailplane

  // --- vertical fin ---
  double fin_area = 0.012;        ///< [m^2]
  double fin_lift_slope = 2.0;    ///< [1/rad]
  double fin_stall_angle = 0.35;  ///< [rad]
  double fin_incidence = 0.0;     ///< [rad]
  double fin_x = -0.91;           ///< [m]
  double fin_y = 0.0;
  double fin_z = -0.05;
  double fin_tr_wash_fraction = 0.2;  ///< epsilon_vf: fraction of the fin in the tail rotor wash

  // --- actuator limits (the controller design; with servos also the servos' travel) [rad] ---
  double limit_theta0 = 0.183;   ///< main collective, +-
  double limit_theta1c = 0.096;  ///< lateral cyclic, +-
  double limit_theta1s = 0.096;  ///< longitudinal cyclic, +-
  double limit_theta0t = 0.35;   ///< tail collective, +-

  // --- drivetrain, engine and governor (rotor_speed options; docs/rotor_speed.md) ---
  double mr_polar_inertia = 0.084;      ///< main rotor (blades, hub, bar) about the shaft [kg m^2]
  double tr_polar_inertia = 1.0e-4;     ///< tail rotor about its shaft [kg m^2]
  double engine_inertia = 3.0e-4;       ///< engine rotating parts at engine speed [kg m^2]
  double engine_gear_ratio = 9.0;       ///< n_es: engine speed / main rotor speed
  double engine_max_power = 2000.0;     ///< P_max [W]
  double engine_peak_speed = 1675.5;    ///< engine speed of maximum power [rad/s]
  double governor_kp = 0.01;            ///< throttle per rad/s of head-speed error
  double governor_ki = 0.02;            ///< throttle per rad of integrated head-speed error
  double governor_tracking_time = 0.5;  ///< anti-windup back-calculation time constant [s]

  // --- skid landing gear and terrain (ground option; docs/ground.md) ---
  double gear_x_front = 0.215;              ///< body x of the skids' front contact points from the c.g. [m]
  double gear_x_rear = -0.215;              ///< body x of the rear contact points [m]
  double gear_y = 0.13;                     ///< half track: the skids at body y = +-gear_y [m]
  double gear_z = 0.153;                    ///< the skids' bottom below the c.g., body z [m]
  double gear_stiffness = 2011.0;           ///< normal stiffness per contact point: m g / (4 x 1 cm) [N/m]
  double gear_damping = 64.2;               ///< normal damping per contact point: zeta 0.5 on m/4 [N s/m]
  double gear_friction = 0.5;               ///< Coulomb friction coefficient, skid on the ground
  double gear_bristle_stiffness = 500.0;    ///< LuGre sigma0 per unit normal load: mu / presliding 1 mm [1/m]
  double gear_bristle_damping = 14.3;       ///< LuGre sigma1 per unit normal load: 2 sqrt(sigma0 / g) [s/m]
  double gear_bristle_damping_speed = 0.1;  ///< v_d of sigma1(v) = sigma1 exp(-(v / v_d)^2) [m/s]
  double ground_altitude = 0.0;             ///< altitude of the flat terrain (its NED z is -ground_altitude) [m]

  // --- servo actuators (servos option; docs/servos.md): the swashplate's (theta0, theta1c,
  // theta1s) and the tail's (theta0t), in blade pitch; their travel is limit_theta* ---
  double servo_frequency = 62.83;  ///< swashplate servos' natural frequency omega_n [rad/s] (10 Hz)
  double servo_damping = 0.7;      ///< swashplate servos' damping ratio zeta
  double servo_rate_limit =
      3.27;  ///< swashplate servos' rate limit in blade pitch [rad/s] (0.08 s/60 deg, 1:4 linkage)
  double tail_servo_frequency = 62.83;  ///< tail servo's natural frequency [rad/s]
  double tail_servo_damping = 0.7;      ///< tail servo's damping ratio
  double tail_servo_rate_limit =
      8.73;  ///< tail servo's rate limit in tail blade pitch [rad/s] (0.06 s/60 deg, 1:2 linkage)

  /// Throws std::invalid_argument "HelicopterParameters: <key> = <value> is invalid: <rule>"
  /// for the first bad value: not finite, outside the field's physical range (Field::range),
  /// or breaking a rule between fields (inertia tensor, paddle radii).
  void validate() const;
  /// The keys, in declaration order.
  static const std::vector<std::string>& keys();

  /// The physical range of a field, in its unit: min <= v <= max, with min < v where
  /// min_open (and v < max where max_open). Every field has one; validate() refuses a
  /// value outside it by key, value and range. Build one with closed(), above() or open().
  struct Range {
    double min, max;
    bool min_open, max_open;
    static constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }  ///< [lo, hi]
    static constexpr Range above(double lo, double hi) { return {lo, hi, true, false}; }    ///< (lo, hi]
    static constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }      ///< (lo, hi)
    bool contains(double v) const { return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max); }
    /// "(0.0, 500.0]" (interval notation, values as Python's repr spells them; "[2, 12]"
    /// with integer = true).
    std::string str(bool integer = false) const;
  };

  /// One field: its key, its member (real or integer; the other pointer is null), unit,
  /// meaning and physical range. The single table behind keys(), validate(), get/set and
  /// the Python bindings. A new field is one line of this table in parameters.cpp; the
  /// range is not optional (see NOTES: how a new field declares its range).
  struct Field {
    const char* key;
    double HelicopterParameters::*real;
    int HelicopterParameters::*integer;
    const char* unit;  ///< "" for dimensionless
    const char* doc;
    Range range;
    Field(const char* k, double HelicopterParameters::*m, const char* u, const char* d, Range r)
        : key(k), real(m), integer(nullptr), unit(u), doc(d), range(r) {}
    Field(const char* k, int HelicopterParameters::*m, const char* u, const char* d, Range r)
        : key(k), real(nullptr), integer(m), unit(u), doc(d), range(r) {}
  };
  static const std::vector<Field>& fields();
  /// The field of that key, or nullptr.
  static const Field* find(const std::string& key);
  /// Value by key (integers as doubles); std::invalid_argument for an unknown key.
  double get(const std::string& key) const;
  /// Set by key; std::invalid_argument for an unknown key or, for an integer field, a value
  /// that is not an integer within the field's range. Does not validate: call validate()
  /// when the set is complete.
  void set(const std::string& key, double value);
};

}  // namespace simmodheli
