#include "simmodheli/model/helicopter.hpp"

#include <sstream>

#include "simmodheli/errors.hpp"

namespace simmodheli {

Helicopter::Helicopter(const HelicopterParameters& params, const ModelOptions& options)
    : p_((params.validate(), params)),
      opt_(options),
      body_(RigidBody::from_moments(params.mass, params.Ixx, params.Iyy, params.Izz, params.Ixz, params.gravity)),
      atm_{params.sea_level_density, params.sea_level_temperature},
      mr_(params, options.flapping, options.ground),
      bar_(params),
      tr_(params),
      fus_(params),
      tp_(params),
      fin_(params),
      drive_(params, options.rotor_speed != RotorSpeedModel::Free),
      gear_(params),
      servos_(params) {
  n_flap_ = opt_.flapping == FlappingModel::Dynamic ? 6 : 0;
  n_bar_ = opt_.flybar == FlybarModel::SecondOrder ? 4 : (opt_.flybar == FlybarModel::FirstOrder ? 2 : 0);
  n_speed_ = opt_.rotor_speed == RotorSpeedModel::Governed ? 2 : (opt_.rotor_speed == RotorSpeedModel::Constant ? 0 : 1);
  n_servo_ = opt_.servos ? 2 * kServos : 0;
  n_states_ = 12 + n_flap_ + n_bar_ + n_speed_ + n_servo_;
  n_inputs_ = opt_.rotor_speed == RotorSpeedModel::Throttle ? kInputs + 1 : kInputs;
  shaft_ = mr_.hub_axes().col(2);  // the shaft axis (e_z untilted) couples Omega with the body rates
  inv_inertia_shaft_ = body_.inertia_inverse() * shaft_;
  if (n_speed_) drive_.check(shaft_.dot(inv_inertia_shaft_));
  for (const char* s : rb::state_names()) state_names_.emplace_back(s);
  if (n_flap_)
    for (const char* s : {"beta0", "beta1c", "beta1s", "beta0_dot", "beta1c_dot", "beta1s_dot"})
      state_names_.emplace_back(s);
  if (n_bar_ >= 2)
    for (const char* s : {"beta1c_flybar", "beta1s_flybar"}) state_names_.emplace_back(s);
  if (n_bar_ == 4)
    for (const char* s : {"beta1c_flybar_dot", "beta1s_flybar_dot"}) state_names_.emplace_back(s);
  if (n_speed_) state_names_.emplace_back("omega");
  if (n_speed_ == 2) state_names_.emplace_back("governor_integral");
  if (n_servo_) {
    for (const char* s : {"theta0_servo", "theta1c_servo", "theta1s_servo", "theta0t_servo"}) state_names_.emplace_back(s);
    for (const char* s : {"theta0_servo_dot", "theta1c_servo_dot", "theta1s_servo_dot", "theta0t_servo_dot"})
      state_names_.emplace_back(s);
  }
  input_names_ = {"theta0", "theta1c", "theta1s", "theta0t"};
  if (n_inputs_ > kInputs) input_names_.emplace_back("throttle");
}

namespace {
void check_finite(const char* what, const std::vector<std::string>& names,
                  const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (values.size() != static_cast<Eigen::Index>(names.size()))  // build the message only on failure
    check_size((std::string("Helicopter: ") + what + " size").c_str(), static_cast<long>(names.size()),
               values.size());
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) {
      std::ostringstream os;
      os << "Helicopter: " << what << " " << names[i] << " = " << values[i] << " is not finite";
      throw std::invalid_argument(os.str());
    }
}

}  // namespace

std::string Helicopter::rotor_angle_message(const Eigen::Ref<const Eigen::VectorXd>& x, int i) const {
  std::ostringstream os;
  os << "Helicopter: state " << state_names_[i] << " = " << x[i] << " rad is beyond the bound |angle| <= "
     << kMaxRotorAngle << " rad of the flapping and bar angles (small-angle rotor theory)";
  return os.str();
}

void Helicopter::check_state(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_finite("state", state_names_, x);
  if (const int i = rotor_angle_violation(x); i >= 0) throw std::invalid_argument(rotor_angle_message(x, i));
}

void Helicopter::check_input(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  check_finite("input", input_names_, u);
  for (Eigen::Index i = 0; i < kInputs; ++i)
    if (!(std::abs(u[i]) < kMaxInputAngle)) {
      std::ostringstream os;
      os << "Helicopter: input " << input_names_[i] << " = " << u[i]
         << " rad is beyond the bound |pitch| < pi/2 rad of the blade pitch inputs";
      throw std::invalid_argument(os.str());
    }
  if (n_inputs_ > kInputs && !(u[kInputs] >= 0.0 && u[kInputs] <= 1.0)) {
    std::ostringstream os;
    os << "Helicopter: input throttle = " << u[kInputs] << " is outside [0, 1]";
    throw std::invalid_argument(os.str());
  }
}

void Helicopter::derivatives(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                             Eigen::Ref<Eigen::VectorXd> xdot, const Eigen::Vector3d* wind_ned) const {
  check_state(x);
  check_input(u);
  check_size("Helicopter: derivative output size", n_states_, xdot.size());
  if (wind_ned && !wind_ned->allFinite()) throw std::invalid_argument("Helicopter: wind_ned is not finite");
  derivatives<double>(x, u, xdot, nullptr, wind_ned);
  check_finite_output("Helicopter: derivative", state_names_, {}, xdot);
}

ComponentLoads<double> Helicopter::component_loads(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                   const Eigen::Ref<const Eigen::VectorXd>& u) const {
  check_state(x);
  check_input(u);
  ComponentLoads<double> loads;
  StateVector<double> xdot(n_states_);
  derivatives<double>(x, u, xdot, &loads);
  return loads;
}

void Helicopter::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                          Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B,
                          const Eigen::Vector3d* wind_ned) const {
  check_state(x);
  check_input(u);
  if (wind_ned && !wind_ned->allFinite()) throw std::invalid_argument("Helicopter: wind_ned is not finite");
  check_size("Helicopter::jacobian: A rows", n_states_, A.rows());
  check_size("Helicopter::jacobian: A columns", n_states_, A.cols());
  check_size("Helicopter::jacobian: B rows", n_states_, B.rows());
  check_size("Helicopter::jacobian: B columns", n_inputs_, B.cols());
  // Forward-mode AD with a fixed number of directions (unused ones stay zero). Fixed size
  // matters: constants then carry zero derivative vectors of the same size, where a dynamic
  // size would mix empty and full vectors; no heap allocation. The paper's models keep
  // their 26 directions; the extended ones take the most any option needs.
  if (n_states_ + n_inputs_ <= kPaperDirections)
    jacobian_ad<kPaperDirections>(x, u, A, B, wind_ned);
  else
    jacobian_ad<kMaxStates + kMaxInputs>(x, u, A, B, wind_ned);
}

template <int N>
void Helicopter::jacobian_ad(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                             Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B,
                             const Eigen::Vector3d* wind_ned) const {
  using JacScalar = AutoDiff<N>;
  const int n = n_states_, m = n_inputs_;
  StateVector<JacScalar> xa(n), da(n);
  InputVector<JacScalar> ua(m);
  for (int i = 0; i < n; ++i) {
    xa[i].value() = x[i];
    xa[i].derivatives().setZero();
    xa[i].derivatives()[i] = 1.0;
  }
  for (int j = 0; j < m; ++j) {
    ua[j].value() = u[j];
    ua[j].derivatives().setZero();
    ua[j].derivatives()[n + j] = 1.0;
  }
  derivatives<JacScalar>(xa, ua, da, nullptr, wind_ned);
  for (int i = 0; i < n; ++i) {
    A.row(i) = da[i].derivatives().head(n).transpose();
    B.row(i) = da[i].derivatives().segment(n, m).transpose();
  }
  StateVector<double> f(n);
  for (int i = 0; i < n; ++i) f[i] = da[i].value();
  check_finite_output("Helicopter: derivative", state_names_, {}, f);
  check_finite_output("Helicopter: Jacobian A", state_names_, state_names_, A);
  check_finite_output("Helicopter: Jacobian B", state_names_, input_names_, B);
}

void HelicopterOde::jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
  if (const int i = model_->rotor_angle_violation(x); i >= 0) throw RecoverableError(model_->rotor_angle_message(x, i));
  B_.resize(model_->n_states(), model_->n_inputs());
  model_->jacobian(x, u_, J, B_, wind_at(t));
}

}  // namespace simmodheli
