#include "simmodheli/model/helicopter.hpp"

#include <sstream>

#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {
// Forward-mode AD scalar with a fixed n_states_max + n_inputs directions (unused ones
// stay zero). Fixed size matters: constants then carry zero derivative vectors of the
// same size, where a dynamic size would mix empty and full vectors. No heap allocation.
using JacScalar = AutoDiff<kMaxStates + kInputs>;
}  // namespace

Helicopter::Helicopter(const HelicopterParameters& params, const ModelOptions& options)
    : p_((params.validate(), params)),
      opt_(options),
      body_(RigidBody::from_moments(params.mass, params.Ixx, params.Iyy, params.Izz, params.Ixz, params.gravity)),
      atm_{params.sea_level_density, params.sea_level_temperature},
      mr_(params, options.flapping),
      bar_(params),
      tr_(params),
      fus_(params),
      tp_(params),
      fin_(params) {
  n_flap_ = opt_.flapping == FlappingModel::Dynamic ? 6 : 0;
  n_bar_ = opt_.flybar == FlybarModel::SecondOrder ? 4 : (opt_.flybar == FlybarModel::FirstOrder ? 2 : 0);
  n_states_ = 12 + n_flap_ + n_bar_;
  for (const char* s : rb::state_names()) state_names_.emplace_back(s);
  if (n_flap_)
    for (const char* s : {"beta0", "beta1c", "beta1s", "beta0_dot", "beta1c_dot", "beta1s_dot"})
      state_names_.emplace_back(s);
  if (n_bar_ >= 2)
    for (const char* s : {"beta1c_flybar", "beta1s_flybar"}) state_names_.emplace_back(s);
  if (n_bar_ == 4)
    for (const char* s : {"beta1c_flybar_dot", "beta1s_flybar_dot"}) state_names_.emplace_back(s);
  input_names_ = {"theta0", "theta1c", "theta1s", "theta0t"};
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
  for (Eigen::Index i = 0; i < u.size(); ++i)
    if (!(std::abs(u[i]) < kMaxInputAngle)) {
      std::ostringstream os;
      os << "Helicopter: input " << input_names_[i] << " = " << u[i]
         << " rad is beyond the bound |pitch| < pi/2 rad of the blade pitch inputs";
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
  const int n = n_states_, m = kInputs;
  StateVector<JacScalar> xa(n), da(n);
  Eigen::Matrix<JacScalar, kInputs, 1> ua;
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

void HelicopterOde::jacobian(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
  if (const int i = model_->rotor_angle_violation(x); i >= 0) throw RecoverableError(model_->rotor_angle_message(x, i));
  B_.resize(model_->n_states(), kInputs);
  model_->jacobian(x, u_, J, B_, calm_ ? nullptr : &wind_);
}

}  // namespace simmodheli
