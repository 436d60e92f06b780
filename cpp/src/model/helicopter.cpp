#include "simmodheli/model/helicopter.hpp"

#include <limits>
#include <sstream>

#include "simmodheli/errors.hpp"

namespace simmodheli {

SIMMODHELI_HELICOPTER_DERIVATIVES_DOUBLE();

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
      drive_(params, options.rotor_speed, mr_.hub_axes().col(2), tr_.spin_axis(), body_.inertia_inverse()),
      gear_(params),
      servos_(params),
      inflow_(params, options.inflow) {
  layout_ = StateLayout(opt_);
  n_states_ = layout_.size;
  n_inputs_ = opt_.rotor_speed == RotorSpeedModel::Throttle ? kInputs + 1 : kInputs;
  shaft_ = mr_.hub_axes().col(2);  // the shaft axis (e_z untilted) couples Omega with the body rates
  spin_rigid_ = drive_.spin_rigid();
  spin_engine_ = drive_.spin_engine();
  if (layout_.count_of(Block::RotorSpeed)) drive_.check();
  for (int b = 0; b < kBlocks; ++b)
    for (int k = 0; k < layout_.count[b]; ++k) rows_.push_back({&kStateBlocks[b].rows[k], &kStateBlocks[b]});
  input_names_ = {"theta0", "theta1c", "theta1s", "theta0t"};
  if (n_inputs_ > kInputs) input_names_.emplace_back("throttle");
  // check_state's bounds, from each row (state_table.hpp); theta's Euler singularity and the
  // altitude's atmosphere are checked where they are used.
  const double big = std::numeric_limits<double>::max();
  for (int i = 0; i < n_states_; ++i) {
    const StateRow& row = *rows_[i].row;
    state_names_.emplace_back(row.name);
    const StateBound& b = row.bound;
    double hi = big;
    switch (b.kind) {
      case BoundKind::Finite: break;
      case BoundKind::Absolute: hi = b.value; break;
      case BoundKind::TimesOmega: hi = b.value * p_.mr_omega * b.factor; break;
      case BoundKind::RotorSpeed: hi = b.value * p_.mr_omega; break;
      case BoundKind::EngineSpeed: hi = b.value * p_.engine_gear_ratio * p_.mr_omega; break;
      case BoundKind::TimesServoRate: hi = b.value * servos_.channel(row.channel).rate_limit; break;
    }
    lower_[i] = b.kind == BoundKind::RotorSpeed ? std::numeric_limits<double>::min() : -hi;  // omega > 0
    upper_[i] = hi;
  }
}

namespace {
void check_finite(const char* what, const std::vector<std::string>& names,
                  const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (values.size() != static_cast<Eigen::Index>(names.size()))  // build the message only on failure
    check_size((std::string("Helicopter: ") + what + " size").c_str(), static_cast<long>(names.size()), values.size());
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) {
      std::ostringstream os;
      os << "Helicopter: " << what << " " << names[i] << " = " << values[i] << " is not finite";
      throw std::invalid_argument(os.str());
    }
}

}  // namespace

std::string Helicopter::state_bound_message(const Eigen::Ref<const Eigen::VectorXd>& x, int i, const char* who,
                                            const char* vector) const {
  std::ostringstream os;
  if (*who) os << who << ": ";
  if (vector)
    os << vector << "[" << i << "] (" << state_names_[i] << ")";
  else
    os << "state " << state_names_[i];
  os << " = " << x[i];
  if (!std::isfinite(x[i])) {
    os << " is not finite";
    return os.str();
  }
  // "<x> <unit> is beyond the bound <lhs> <= <bound> <unit> of the <what>" (the row's words).
  const StateRow& row = *rows_[i].row;
  const StateBound& b = row.bound;
  std::string what = b.what;
  const auto fill = [&what](const char* key, double v) {
    std::ostringstream n;
    n << v;
    for (std::size_t at; (at = what.find(key)) != std::string::npos;)
      what.replace(at, std::string(key).size(), n.str());
  };
  fill("{ratio}", b.value);
  fill("{factor}", b.factor);
  os << " " << row.unit << (b.kind == BoundKind::RotorSpeed ? " is outside" : " is beyond") << " the bound " << b.lhs
     << " <= ";
  if (b.bound_text)
    os << b.bound_text;
  else
    os << upper_[i];
  os << " " << row.unit << " of the " << what;
  return os.str();
}

void Helicopter::check_state(const Eigen::Ref<const Eigen::VectorXd>& x, const char* who, const char* vector) const {
  if (x.size() != n_states_)  // build the message only on failure
    check_size((std::string(who) + ": " + (vector ? vector : "state") + " size").c_str(), n_states_, x.size());
  if (const int i = state_bound_violation(x); i >= 0)
    throw std::invalid_argument(state_bound_message(x, i, who, vector));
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
  else if (n_states_ + n_inputs_ <= kOneExtensionDirections)
    jacobian_ad<kOneExtensionDirections>(x, u, A, B, wind_ned);
  else
    jacobian_ad<kMaxDirections>(x, u, A, B, wind_ned);
}

void HelicopterOde::jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
  if (const int i = model_->state_bound_violation(x); i >= 0) throw RecoverableError(model_->state_bound_message(x, i));
  B_.resize(model_->n_states(), model_->n_inputs());
  model_->jacobian(x, u_, J, B_, wind_at(t));
}

}  // namespace simmodheli
