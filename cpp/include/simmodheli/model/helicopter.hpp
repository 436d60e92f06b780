#pragma once
// The assembled helicopter: eq. (2) sums the loads of the main rotor, tail rotor,
// fuselage, tailplane and fin; eq. (1) moves the rigid body. The model is stateless:
// build it once from the parameters and the model options, then call derivatives(x, u).
//
// State vector: the blocks of model/state_table.hpp that the options enable, in order:
// u v w p q r phi theta psi x y z (rigid body), the flapping (dynamic flapping), the bar's
// flapping (flybar), omega, engine_speed and governor_integral (rotor_speed), the servo positions and
// rates (servos), the skids' bristle deflections (ground), the inflow (inflow); state_rows() gives each state's
// row (unit, bound, tolerance, group, meaning). Inputs: theta0 theta1c theta1s theta0t
// [rad] (with servos, the servos' commands) (and throttle for rotor_speed = Throttle).
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "simmodheli/components/atmosphere.hpp"
#include "simmodheli/autodiff.hpp"
#include "simmodheli/components/drivetrain.hpp"
#include "simmodheli/components/dynamic_inflow.hpp"
#include "simmodheli/components/landing_gear.hpp"
#include "simmodheli/components/servo.hpp"
#include "simmodheli/components/fin.hpp"
#include "simmodheli/components/flybar.hpp"
#include "simmodheli/components/fuselage.hpp"
#include "simmodheli/numerics/integrator.hpp"
#include "simmodheli/components/main_rotor.hpp"
#include "simmodheli/parameters/helicopter_parameters.hpp"
#include "simmodheli/model/state_table.hpp"
#include "simmodheli/components/rigid_body.hpp"
#include "simmodheli/components/tail_rotor.hpp"
#include "simmodheli/components/tailplane.hpp"
#include "simmodheli/errors.hpp"

namespace simmodheli {

template <class S>
using StateVector = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxStates, 1>;
template <class S>
using InputVector = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxInputs, 1>;

/// Loads of each component and rotor quantities, for analysis.
template <class S>
struct ComponentLoads {
  Loads<S> main_rotor, tail_rotor, fuselage, tailplane, fin, total;
  S mr_thrust_coefficient = S(0.0), mr_lambda0 = S(0.0), mr_lambda1c = S(0.0), mr_lambda1s = S(0.0);
  // -Omega w x c_rigid: the engine's and tail rotor's gyroscopic moment (spin coupling; not in total)
  Eigen::Matrix<S, 3, 1> gyroscopic_moment = Eigen::Matrix<S, 3, 1>::Zero();
  S mr_torque = S(0.0), tr_thrust = S(0.0), tr_lambda0 = S(0.0), tr_torque = S(0.0), density = S(0.0);
  // Drivetrain (the constant-speed model: rotor speed mr_omega, no engine).
  // engine_torque: the torque the engine gives the main shaft (through the clutch, n_es Q_c);
  // engine_speed and clutch_torque (at the engine shaft): the models with an engine state.
  S rotor_speed = S(0.0), rotor_speed_dot = S(0.0), throttle = S(0.0), engine_torque = S(0.0);
  S engine_speed = S(0.0), clutch_torque = S(0.0);
  Eigen::Matrix<S, 3, 1> beta = Eigen::Matrix<S, 3, 1>::Zero();
  Eigen::Matrix<S, 2, 1> blade_cyclic = Eigen::Matrix<S, 2, 1>::Zero();
  // The blade pitch the rotors see: theta0 theta1c theta1s theta0t (the inputs, or the
  // servo positions with servos).
  Eigen::Matrix<S, 4, 1> blade_pitch = Eigen::Matrix<S, 4, 1>::Zero();
  // Ground (the ground option; zero without it): the skids' contact loads, the deepest
  // contact point's penetration (negative: the lowest point's height above the ground),
  // the hub's height above the ground and the ground-effect coefficient (R / 4h)^2.
  Loads<S> landing_gear;
  S gear_penetration = S(0.0), rotor_height = S(0.0), ground_effect = S(0.0);
};

class Helicopter {
 public:
  Helicopter(const HelicopterParameters& params, const ModelOptions& options = {});

  const HelicopterParameters& parameters() const { return p_; }
  const ModelOptions& options() const { return opt_; }
  int n_states() const { return n_states_; }
  /// 4 (blade pitch) or 5 (and the throttle, rotor_speed = Throttle).
  int n_inputs() const { return n_inputs_; }
  /// The option set's state blocks: each one's offset and row count.
  const StateLayout& layout() const { return layout_; }
  int flapping_offset() const { return layout_.offset_of(Block::Flapping); }
  int flybar_offset() const { return layout_.offset_of(Block::Flybar); }
  /// Index of the rotor-speed state omega (then engine_speed, governor_integral), if the speed varies.
  int rotor_speed_offset() const { return layout_.offset_of(Block::RotorSpeed); }
  bool variable_rotor_speed() const { return opt_.rotor_speed != RotorSpeedModel::Constant; }
  /// Whether the spinning parts' angular momentum is in the equations: a variable rotor
  /// speed, or the gyroscopic option (docs/rotor_speed.md §2).
  bool spin_coupling() const { return variable_rotor_speed() || opt_.gyroscopic; }
  /// c_rigid = h / Omega of the rigidly spinning parts (engine, tail rotor), body axes [kg m^2].
  const Eigen::Vector3d& rigid_spin_momentum() const { return spin_rigid_; }
  /// Index of the first servo state (theta0_servo; the rates follow the four positions).
  int servo_offset() const { return layout_.offset_of(Block::Servos); }
  bool has_servos() const { return opt_.servos; }
  /// Index of the first bristle state (ground option): LandingGear::kStates of them.
  int ground_offset() const { return layout_.offset_of(Block::Ground); }
  /// Index of the first dynamic inflow state (lambda0; inflow option), DynamicInflow::count of them.
  int inflow_offset() const { return layout_.offset_of(Block::Inflow); }
  const std::vector<std::string>& state_names() const { return state_names_; }
  /// Each state's row of the state table (state_names() order) and its block.
  const std::vector<StateTableEntry>& state_rows() const { return rows_; }
  const std::vector<std::string>& input_names() const { return input_names_; }
  const RigidBody& body() const { return body_; }
  const MainRotor& main_rotor() const { return mr_; }
  const Flybar& flybar() const { return bar_; }
  const TailRotor& tail_rotor() const { return tr_; }
  const Drivetrain& drivetrain() const { return drive_; }
  const LandingGear& landing_gear() const { return gear_; }
  const Servos& servos() const { return servos_; }
  const DynamicInflow& dynamic_inflow() const { return inflow_; }

  /// dx/dt = f(x, u). Throws std::invalid_argument for a state outside the model's
  /// domain (Euler singularity, altitude outside the atmosphere model), SolverError if
  /// an inflow iteration fails. No heap allocation for S = double.
  /// wind_ned: a uniform wind in earth axes [m/s] (null: still air). The aerodynamic
  /// loads see the air-relative velocity v - R(lambda)^T wind (Etkin, "Dynamics of
  /// Atmospheric Flight"; gust gradients neglected); the rigid body moves with v.
  template <class S, class DX, class DU, class DO>
  void derivatives(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u, Eigen::MatrixBase<DO>& xdot,
                   ComponentLoads<S>* loads = nullptr, const Eigen::Vector3d* wind_ned = nullptr) const;

  /// Checked double entry points: sizes, finiteness and the rotor angle bound of x and u,
  /// then the output, naming the first non-finite derivative (a parameter set or a state
  /// far outside the model's domain) in a std::invalid_argument.
  void derivatives(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   Eigen::Ref<Eigen::VectorXd> xdot, const Eigen::Vector3d* wind_ned = nullptr) const;
  ComponentLoads<double> component_loads(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const Eigen::Ref<const Eigen::VectorXd>& u) const;
  /// Exact Jacobians (forward-mode automatic differentiation): A = df/dx, B = df/du;
  /// checked as derivatives() is, a non-finite entry named as A[row, column].
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B,
                const Eigen::Vector3d* wind_ned = nullptr) const;
  /// Sizes, finiteness and the state bounds (kMaxRotorAngle, kMaxBodySpeed,
  /// kMaxBodyRateRatio, kMaxRotorRateRatio, kMaxRotorSpeedRatio); std::invalid_argument
  /// naming the state and its value: "<who>: state beta0 = ..." or, given a vector name
  /// (the argument), "<who>: x0[12] (beta0) = ...".
  void check_state(const Eigen::Ref<const Eigen::VectorXd>& x, const char* who = "Helicopter",
                   const char* vector = nullptr) const;
  void check_input(const Eigen::Ref<const Eigen::VectorXd>& u) const;
  /// The index of the first state that is not finite or beyond its bound (check_state),
  /// -1 if none. Cheap: the integrators' right-hand sides call it at every evaluation
  /// (beyond the bounds a recoverable failure: the integrator retries a smaller step).
  template <class D>
  int state_bound_violation(const Eigen::MatrixBase<D>& x) const {
    // One pass without early exit (the compiler vectorises it), the index only on a violation.
    bool inside = true;
    for (int i = 0; i < n_states_; ++i) inside &= (x[i] >= lower_[i]) & (x[i] <= upper_[i]);  // false for NaN
    if (inside) return -1;
    for (int i = 0; i < n_states_; ++i)
      if (!(x[i] >= lower_[i] && x[i] <= upper_[i])) return i;
    return -1;
  }
  /// The bounds check_state applies, per state [SI, rad]; +-DBL_MAX for unbounded states.
  double state_lower_bound(int i) const { return lower_[i]; }
  double state_upper_bound(int i) const { return upper_[i]; }
  /// "Helicopter: state beta1c = 1.2 rad is beyond the bound ..." for state_bound_violation(x) = i
  /// (with a vector name: "simulate: x0[13] (beta1c) = 1.2 rad is beyond ..."; who = "": no prefix).
  std::string state_bound_message(const Eigen::Ref<const Eigen::VectorXd>& x, int i, const char* who = "Helicopter",
                                  const char* vector = nullptr) const;

 private:
  HelicopterParameters p_;
  ModelOptions opt_;
  RigidBody body_;
  Atmosphere atm_;
  MainRotor mr_;
  Flybar bar_;
  TailRotor tr_;
  Fuselage fus_;
  Tailplane tp_;
  Fin fin_;
  Drivetrain drive_;
  LandingGear gear_;
  Servos servos_;
  DynamicInflow inflow_;
  Eigen::Vector3d shaft_;  // the shaft axis e in body axes
  // h / Omega of the rigidly spinning parts (c_rigid) and h_e / omega_e of the engine behind
  // its clutch (Drivetrain::spin_rigid, spin_engine)
  Eigen::Vector3d spin_rigid_, spin_engine_;
  StateLayout layout_;
  int n_states_ = 12, n_inputs_ = kInputs;
  std::vector<StateTableEntry> rows_;
  std::array<double, kMaxStates> lower_{}, upper_{};  // check_state's bounds
  template <int N>
  void jacobian_ad(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B, const Eigen::Vector3d* wind_ned) const;
  std::vector<std::string> state_names_, input_names_;
};

template <class S, class DX, class DU, class DO>
void Helicopter::derivatives(const Eigen::MatrixBase<DX>& x, const Eigen::MatrixBase<DU>& u,
                             Eigen::MatrixBase<DO>& xdot, ComponentLoads<S>* out,
                             const Eigen::Vector3d* wind_ned) const {
  Eigen::Matrix<S, 3, 1> v(x[rb::U], x[rb::V], x[rb::W]);  // air-relative below
  // The attitude's R(lambda) for the wind and the ground, its trigonometry shared with the rigid body.
  const bool attitude = wind_ned || opt_.ground;
  EulerTrig<S> trig;
  Matrix3<S> R;
  if (attitude) {
    trig = EulerTrig<S>(x[rb::PHI], x[rb::THETA], x[rb::PSI]);
    R = trig.rotation_body_to_earth();
  }
  if (wind_ned) v -= R.transpose() * wind_ned->template cast<S>();
  const Eigen::Matrix<S, 3, 1> w(x[rb::P], x[rb::Q], x[rb::R]);
  const S rho = atm_.density<S>(-x[rb::Z]);
  const bool variable = opt_.rotor_speed != RotorSpeedModel::Constant;
  const int rs = rotor_speed_offset();
  const S omega = variable ? S(x[rs]) : S(p_.mr_omega);
  // The rotors' blade speeds relative to the air (spin coupling): Omega is relative to the
  // fuselage, so the main rotor turns at Omega - s w.e and the tail rotor at
  // n_tr Omega + w.a_tr in the non-rotating air (docs/rotor_speed.md §2).
  const bool spin = variable || opt_.gyroscopic;
  S omega_mr = omega, omega_tr = omega;
  if (spin) {
    omega_mr = omega - S(p_.mr_rotation >= 0 ? 1.0 : -1.0) * w.dot(shaft_.cast<S>());
    omega_tr = omega + w.dot(tr_.spin_axis().cast<S>()) * S(1.0 / p_.tr_gear_ratio);
  }
  // The blade pitch: the inputs, or with servos the servo positions (the inputs command them).
  const int so = servo_offset();
  const auto pitch = [&](int i) -> S { return opt_.servos ? S(x[so + i]) : S(u[i]); };

  // Main rotor, with the blade cyclic from the inputs (no bar) or the bar states.
  MainRotorInput<S> in;
  if (spin)
    mr_.kinematics<S>(v, w, omega_mr, in);
  else
    mr_.kinematics<S>(v, w, in);
  in.rho = rho;
  in.theta0 = pitch(0);
  // Ground: the hub's height above the flat terrain (ground effect) and the skids' contact.
  Loads<S> gear;
  S penetration = S(0.0), hub_height = S(0.0);
  if (opt_.ground) {
    const Matrix3<S>& Rg = R;
    const Eigen::Matrix<S, 3, 1> pos(x[rb::X], x[rb::Y], x[rb::Z]), vb(x[rb::U], x[rb::V], x[rb::W]);
    const double ground_z = -p_.ground_altitude;  // NED
    hub_height = S(ground_z) - (pos.z() + (Rg * mr_.hub().cast<S>()).z());
    in.ground = mr_.ground_coefficient<S>(hub_height);
    const int go = ground_offset();
    Eigen::Matrix<S, LandingGear::kStates, 1> z, z_dot;
    for (int i = 0; i < LandingGear::kStates; ++i) z[i] = S(x[go + i]);
    gear = gear_.evaluate<S>(Rg, pos, vb, w, ground_z, z, z_dot, &penetration);  // inertial velocity
    for (int i = 0; i < LandingGear::kStates; ++i) xdot[go + i] = z_dot[i];
  }
  const int fb = flybar_offset();
  Eigen::Matrix<S, 2, 1> sigma;
  sigma << pitch(1), pitch(2);
  if (opt_.flybar == FlybarModel::None) {
    in.theta1c = sigma[0];
    in.theta1s = sigma[1];
  } else {
    const Eigen::Matrix<S, 2, 1> b(x[fb], x[fb + 1]);
    const Eigen::Matrix<S, 2, 1> th = bar_.blade_cyclic<S>(sigma, b);  // eq. (13)
    in.theta1c = th[0];
    in.theta1s = th[1];
  }
  const int fo = flapping_offset();
  if (opt_.flapping == FlappingModel::Dynamic) {
    S inv_om = S(1.0 / p_.mr_omega);
    if (spin) inv_om = S(1.0) / omega_mr;
    in.beta0 = x[fo];
    in.beta1c = x[fo + 1];
    in.beta1s = x[fo + 2];
    in.dbeta0 = x[fo + 3] * inv_om;
    in.dbeta1c = x[fo + 4] * inv_om;
    in.dbeta1s = x[fo + 5] * inv_om;
  } else {
    in.beta0 = in.beta1c = in.beta1s = in.dbeta0 = in.dbeta1c = in.dbeta1s = S(0.0);
  }
  // The inflow: solved (quasi-steady) or the dynamic inflow's states.
  const int io = inflow_offset(), ni = layout_.count_of(Block::Inflow);
  S lam[3], lam_dot[3];
  for (int i = 0; i < ni; ++i) lam[i] = S(x[io + i]);
  const MainRotorOutput<S> mr = ni ? inflow_.rotor<S>(mr_, in, lam) : mr_.evaluate<S>(in);
  if (ni) inflow_.derivatives<S>(in, mr, lam, lam_dot);
  const S theta0t = pitch(3);
  const TailRotorOutput<S> tr = tr_.evaluate<S>(v, w, theta0t, rho, spin ? &omega_tr : nullptr);
  const Loads<S> fus = fus_.evaluate<S>(v, w, mr.induced_velocity, rho);
  const Loads<S> tp = tp_.evaluate<S>(v, w, mr.induced_velocity, rho);
  const Loads<S> fin = fin_.evaluate<S>(v, w, tr.induced_velocity, tr_.thrust_axis(), rho);

  // Eq. (2): the sum of the forces and moments at the centre of mass.
  Eigen::Matrix<S, 3, 1> f = mr.loads.force + tr.loads.force + fus.force + tp.force + fin.force;
  Eigen::Matrix<S, 3, 1> n = mr.loads.moment + tr.loads.moment + fus.moment + tp.moment + fin.moment;
  if (opt_.ground) {
    f += gear.force;
    n += gear.moment;
  }
  Eigen::Matrix<S, rb::kSize, 1> rbdot;
  Eigen::Matrix<S, 3, 1> gyro = Eigen::Matrix<S, 3, 1>::Zero();
  const bool engine = drive_.engine_state();
  const S omega_e = engine ? S(x[rs + 1]) : S(0.0);
  if (spin) gyro = -omega * w.cross(spin_rigid_.cast<S>());  // the tail rotor's (and the engine's at constant speed)
  if (engine) gyro -= omega_e * w.cross(spin_engine_.cast<S>());  // the engine's behind its clutch
  body_.derivatives<S>(x.template head<rb::kSize>(), f, spin ? Eigen::Matrix<S, 3, 1>(n + gyro) : n, rbdot,
                       attitude ? &trig : nullptr);  // inertial v, eq. (1)

  // Drivetrain: the engine (throttle from the governor or the input) behind its one-way
  // clutch, or none (free), against the rotors' aerodynamic torques, coupled with the body.
  S omega_dot = S(0.0), throttle = S(0.0), q_shaft = S(0.0), q_clutch = S(0.0);
  if (variable) {
    if (opt_.rotor_speed == RotorSpeedModel::Governed) {
      S xi_dot;
      throttle = drive_.governor<S>(omega, S(x[rs + 2]), xi_dot);
      xdot[rs + 2] = xi_dot;
    } else if (opt_.rotor_speed == RotorSpeedModel::Throttle) {
      throttle = S(u[kInputs]);
    }
    Eigen::Matrix<S, 3, 1> wdot = rbdot.template segment<3>(rb::P);
    const S q_air = -mr.torque - S(p_.tr_gear_ratio) * tr.torque;
    if (engine) {
      q_clutch = drive_.clutch_torque<S>(omega_e, omega);
      q_shaft = S(p_.engine_gear_ratio) * q_clutch;
      S engine_dot;
      omega_dot = drive_.accelerations<S>(wdot, q_shaft + q_air, drive_.engine_torque<S>(throttle, omega_e) - q_clutch,
                                          engine_dot);
      xdot[rs + 1] = engine_dot;
    } else {
      omega_dot = drive_.accelerations<S>(wdot, q_air);
    }
    rbdot.template segment<3>(rb::P) = wdot;
    xdot[rs] = omega_dot;
  }
  xdot.template head<rb::kSize>() = rbdot;
  if (ni) {
    // The states are normalised by the blade speed Omega - s w.e: -lambda Omega'/Omega.
    S om_dot = omega_dot;
    if (spin) om_dot -= S(p_.mr_rotation >= 0 ? 1.0 : -1.0) * rbdot.template segment<3>(rb::P).dot(shaft_.cast<S>());
    for (int i = 0; i < ni; ++i) xdot[io + i] = spin ? S(lam_dot[i] - lam[i] * om_dot / omega_mr) : lam_dot[i];
  }

  if (opt_.flapping == FlappingModel::Dynamic) {
    for (int i = 0; i < 3; ++i) {
      xdot[fo + i] = x[fo + 3 + i];
      xdot[fo + 3 + i] = mr.beta_accel[i];
    }
    if (variable) {
      // The multiblade transformation at a varying rotor speed: d2/dt2 of
      // beta1c cos(psi) + beta1s sin(psi) adds Omega' beta1s to the cosine row and
      // -Omega' beta1c to the sine row of the blade's inertia.
      xdot[fo + 4] -= omega_dot * x[fo + 2];
      xdot[fo + 5] += omega_dot * x[fo + 1];
    }
  }
  if (opt_.flybar != FlybarModel::None) {
    const Eigen::Matrix<S, 2, 1> b(x[fb], x[fb + 1]);
    const Eigen::Matrix<S, 2, 1> db = opt_.flybar == FlybarModel::SecondOrder
                                          ? Eigen::Matrix<S, 2, 1>(x[fb + 2], x[fb + 3])
                                          : Eigen::Matrix<S, 2, 1>::Zero();
    const Eigen::Matrix<S, 2, 1> d =
        bar_.dynamics<S>(opt_.flybar, b, db, sigma, in.mu_x, in.mu_y, in.mu_z, in.pbar, in.qbar, mr.lambda0,
                         mr.lambda1c, mr.lambda1s, rho, spin ? &omega_mr : nullptr);
    if (opt_.flybar == FlybarModel::SecondOrder) {
      xdot[fb] = x[fb + 2];
      xdot[fb + 1] = x[fb + 3];
      xdot[fb + 2] = d[0];
      xdot[fb + 3] = d[1];
      if (variable) {  // as for the blades: the bar turns with the rotor
        xdot[fb + 2] -= omega_dot * x[fb + 1];
        xdot[fb + 3] += omega_dot * x[fb];
      }
    } else {
      xdot[fb] = d[0];
      xdot[fb + 1] = d[1];
    }
  }

  if (opt_.servos)
    for (int i = 0; i < kServos; ++i) {
      xdot[so + i] = x[so + kServos + i];
      xdot[so + kServos + i] = servos_.acceleration<S>(i, S(u[i]), S(x[so + i]), S(x[so + kServos + i]));
    }

  if (out) {
    out->main_rotor = mr.loads;
    out->tail_rotor = tr.loads;
    out->fuselage = fus;
    out->tailplane = tp;
    out->fin = fin;
    out->total.force = f;
    out->total.moment = n;
    out->gyroscopic_moment = gyro;
    out->mr_thrust_coefficient = mr.CT;
    out->mr_lambda0 = mr.lambda0;
    out->mr_lambda1c = mr.lambda1c;
    out->mr_lambda1s = mr.lambda1s;
    out->mr_torque = mr.torque;
    out->tr_thrust = tr.thrust;
    out->tr_lambda0 = tr.lambda0;
    out->tr_torque = tr.torque;
    out->density = rho;
    out->beta = mr.beta;
    out->blade_cyclic << in.theta1c, in.theta1s;
    out->blade_pitch << pitch(0), pitch(1), pitch(2), pitch(3);
    out->rotor_speed = omega;
    out->rotor_speed_dot = omega_dot;
    out->throttle = throttle;
    out->engine_torque = q_shaft;
    out->engine_speed = omega_e;
    out->clutch_torque = q_clutch;
    out->landing_gear = gear;
    out->gear_penetration = penetration;
    out->rotor_height = hub_height;
    out->ground_effect = in.ground;
  }
}

// The right-hand side is compiled once per scalar type and argument types, in the units
// that instantiate it explicitly (src/model/helicopter.cpp for double, one
// src/model/jacobian_*.cpp per number of AD directions, so that the three compile in
// parallel); every other unit that includes this header links against them instead of
// compiling the model again (6 to 13 s of CPU per unit: docs/development.md, "Build times").
#define SIMMODHELI_HELICOPTER_DERIVATIVES(S, DX, DU, DO)                                                           \
  template void Helicopter::derivatives<S, DX, DU, DO>(const Eigen::MatrixBase<DX>&, const Eigen::MatrixBase<DU>&, \
                                                       Eigen::MatrixBase<DO>&, ComponentLoads<S>*,                 \
                                                       const Eigen::Vector3d*) const
/// HelicopterOde::rhs's arguments, and the trim's and the batch's (fixed-capacity vectors).
#define SIMMODHELI_HELICOPTER_DERIVATIVES_DOUBLE(PREFIX)                                                   \
  PREFIX SIMMODHELI_HELICOPTER_DERIVATIVES(double, Eigen::Ref<const Eigen::VectorXd>, InputVector<double>, \
                                           Eigen::Ref<Eigen::VectorXd>);                                   \
  PREFIX SIMMODHELI_HELICOPTER_DERIVATIVES(double, StateVector<double>, InputVector<double>, StateVector<double>)
/// The exact Jacobian's arguments with N directions (Helicopter::jacobian, the trim).
#define SIMMODHELI_HELICOPTER_DERIVATIVES_AD(PREFIX, N)                                                     \
  PREFIX SIMMODHELI_HELICOPTER_DERIVATIVES(AutoDiff<N>, StateVector<AutoDiff<N>>, InputVector<AutoDiff<N>>, \
                                           StateVector<AutoDiff<N>>)

SIMMODHELI_HELICOPTER_DERIVATIVES_DOUBLE(extern);
SIMMODHELI_HELICOPTER_DERIVATIVES_AD(extern, kPaperDirections);
SIMMODHELI_HELICOPTER_DERIVATIVES_AD(extern, kOneExtensionDirections);
SIMMODHELI_HELICOPTER_DERIVATIVES_AD(extern, kMaxDirections);

/// The helicopter under an input held constant (zero-order hold), as an ODE for the
/// integrator, with the exact Jacobian.
class HelicopterOde final : public OdeSystem {
 public:
  HelicopterOde(std::shared_ptr<const Helicopter> model, const Eigen::Ref<const Eigen::VectorXd>& u)
      : model_(std::move(model)), u_(u) {}
  int size() const override { return model_->n_states(); }
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot) override {
    if (const int i = model_->state_bound_violation(x); i >= 0)
      throw RecoverableError(model_->state_bound_message(x, i));
    model_->derivatives<double>(x, u_, xdot, nullptr, wind_at(t));
  }
  bool has_jacobian() const override { return true; }
  void jacobian(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) override;
  /// The rotor and bar modes move with the rotor speed (their frequencies and the flap
  /// damping scale with it): with a variable rotor speed, Omega / mr_omega.
  int n_scheduling() const override { return model_->variable_rotor_speed() ? 1 : 0; }
  void scheduling_rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot,
                      Eigen::Ref<Eigen::VectorXd> s) override {
    rhs(t, x, xdot);
    s[0] = x[model_->rotor_speed_offset()] / model_->parameters().mr_omega;
  }
  void set_input(const Eigen::Ref<const Eigen::VectorXd>& u) { u_ = u; }
  const InputVector<double>& input() const { return u_; }
  /// A uniform wind in earth axes (NED) [m/s], held constant.
  void set_wind(const Eigen::Vector3d& wind_ned) { set_wind(wind_ned, Eigen::Vector3d::Zero(), 0.0); }
  /// A uniform wind given by its Taylor polynomial about t_ref (at most cubic):
  /// wind_ned + rate s + acceleration s^2 / 2 + jerk s^3 / 6, s = t - t_ref, in [m/s],
  /// [m/s^2], [m/s^3], [m/s^4]: held (all rates zero), linear, or one piece of a cubic
  /// interpolant between samples of a turbulence process.
  void set_wind(const Eigen::Vector3d& wind_ned, const Eigen::Vector3d& rate, double t_ref,
                const Eigen::Vector3d& acceleration = Eigen::Vector3d::Zero(),
                const Eigen::Vector3d& jerk = Eigen::Vector3d::Zero()) {
    wind_ = wind_ned;
    c_.col(0) = rate;
    c_.col(1) = 0.5 * acceleration;
    c_.col(2) = jerk / 6.0;
    t_ref_ = t_ref;
    degree_ = !jerk.isZero(0.0) ? 3 : !acceleration.isZero(0.0) ? 2 : !rate.isZero(0.0) ? 1 : 0;
    calm_ = degree_ == 0 && wind_ned.isZero(0.0);
  }
  /// The wind at t_ref and its rate there.
  const Eigen::Vector3d& wind() const { return wind_; }
  Eigen::Vector3d wind_rate() const { return c_.col(0); }
  double wind_time() const { return t_ref_; }
  /// The wind at time t [m/s] and its rate [m/s^2].
  Eigen::Vector3d wind(double t) const {
    const double s = t - t_ref_;
    return wind_ + s * (c_.col(0) + s * (c_.col(1) + s * c_.col(2)));
  }
  Eigen::Vector3d wind_rate(double t) const {
    const double s = t - t_ref_;
    return c_.col(0) + s * (2.0 * c_.col(1) + 3.0 * s * c_.col(2));
  }
  /// True when the wind varies in time (a polynomial of degree >= 1).
  bool wind_varies() const { return degree_ > 0; }

 private:
  std::shared_ptr<const Helicopter> model_;
  InputVector<double> u_;
  // The wind the right-hand side sees at t (nullptr: calm air).
  const Eigen::Vector3d* wind_at(double t) {
    if (degree_ == 0) return calm_ ? nullptr : &wind_;
    const double s = t - t_ref_;
    if (degree_ == 1)
      wind_t_ = wind_ + s * c_.col(0);
    else
      wind_t_ = wind_ + s * (c_.col(0) + s * (c_.col(1) + s * c_.col(2)));  // Horner
    return &wind_t_;
  }
  Eigen::Vector3d wind_ = Eigen::Vector3d::Zero(), wind_t_;
  Eigen::Matrix3d c_ = Eigen::Matrix3d::Zero();  // columns: rate, acceleration / 2, jerk / 6
  double t_ref_ = 0.0;
  bool calm_ = true;
  int degree_ = 0;
  Eigen::MatrixXd B_;  // scratch
};

}  // namespace simmodheli
