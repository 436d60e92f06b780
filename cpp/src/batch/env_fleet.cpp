#include "simmodheli/batch/env_fleet.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "simmodheli/detail/python_repr.hpp"
#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {
constexpr double kPi = 3.141592653589793;
}  // namespace

EnvFleet::EnvFleet(SimulatorBatch& batch, EnvFleetSettings settings, const Eigen::Ref<const Eigen::VectorXf>& high_)
    : batch_(batch), settings_(std::move(settings)) {
  const int N = batch_.size(), n = batch_.n_states();
  const EnvFleetSettings& s = settings_;
  if (!(s.dt > 0.0) || !std::isfinite(s.dt)) throw std::invalid_argument("EnvFleet: dt must be positive and finite");
  if (s.n_steps < 1) throw std::invalid_argument("EnvFleet: n_steps must be >= 1");
  check_size("EnvFleet: rows of reference (n_steps + 1)", s.n_steps + 1, s.reference.rows());
  check_size("EnvFleet: columns of reference (position, velocity, heading)", 7, s.reference.cols());
  for (int j = 0; j < 4; ++j)
    if (!(s.limit[j] > 0.0)) throw std::invalid_argument("EnvFleet: the actuator limits must be positive");
  for (int b : s.body)
    if (b < 0 || b >= n) throw std::invalid_argument("EnvFleet: a body state index is outside the state vector");
  check_size("EnvFleet: noise_std (one per noisy observation)", static_cast<long>(s.noisy.size()),
             static_cast<long>(s.noise_std.size()));
  for (std::size_t q = 0; q < s.noisy.size(); ++q)
    if (s.noisy[q] < 0 || s.noisy[q] >= kEnvObservations || (q > 0 && s.noisy[q] <= s.noisy[q - 1]))
      throw std::invalid_argument("EnvFleet: the noisy observations must be ascending indices below 20");
  if (s.noise_block < 1) throw std::invalid_argument("EnvFleet: noise_block must be >= 1");
  check_size("EnvFleet: length of high (observations)", kEnvObservations, high_.size());
  n_gust_ = s.gusts.dim();
  neg_limit_ = -s.limit;
  states = batch_.states();
  u_applied = s.u_trim.transpose().replicate(N, 1);
  saturated = Bools::Zero(N, 4);
  wind = EnvRows::Zero(N, 3);
  prev_action = EnvRows::Zero(N, 4);
  gust_state = EnvRows::Zero(N, n_gust_);
  block = EnvRows::Zero(N, static_cast<Eigen::Index>(s.noise_block) * width());
  cursor = Counts::Constant(N, s.noise_block);
  k = Counts::Zero(N);
  obs = Floats::Zero(N, kEnvObservations);
  high = high_;
  neg_cost = Eigen::VectorXd::Zero(N);
  rate_term = Eigen::VectorXd::Zero(N);
  terminated = Bools::Zero(N, 1);
  truncated = Bools::Zero(N, 1);
  refused = Bools::Zero(N, 1);
  previous_ = states;
  refusals_.resize(N);
}

std::vector<int> EnvFleet::exhausted(const std::vector<char>& active) const {
  std::vector<int> out;
  if (width() == 0) return out;
  for (int i = 0; i < size(); ++i)
    if (is_active(active, i) && cursor[i] >= settings_.noise_block) out.push_back(i);
  return out;
}

const EnvRefusal& EnvFleet::refusal(int i) const {
  if (i < 0 || i >= size()) throw std::out_of_range("EnvFleet::refusal: member " + std::to_string(i));
  return refusals_[i];
}

void EnvFleet::observe(int i, const double* noise, const double* rate, float* out, EnvCost& cost) const {
  const EnvFleetSettings& s = settings_;
  double b[12], c[3], sn[3], o[kEnvObservations];
  for (int r = 0; r < 12; ++r) b[r] = states(i, s.body[r]);
  for (int r = 0; r < 3; ++r) {
    c[r] = std::cos(b[6 + r]);
    sn[r] = std::sin(b[6 + r]);
  }
  const std::int64_t row = std::min<std::int64_t>(k[i], s.n_steps);
  env_evaluate_member(b, c, sn, &s.reference(row, 0), &prev_action(i, 0), rate, s.terms, o, cost);
  for (int r = 6; r < 8; ++r)  // roll and pitch wrapped to [-pi, pi), as psi is
    if (!(o[r] < kPi && o[r] >= -kPi)) o[r] = env_wrap_angle(o[r]);
  for (std::size_t q = 0; q < s.noisy.size(); ++q)
    o[s.noisy[q]] += std::min(std::max(noise[q], -s.noise_clip), s.noise_clip) * s.noise_std[q];
  for (int r = 0; r < kEnvObservations; ++r) out[r] = static_cast<float>(o[r]);
}

void EnvFleet::reset_member(int i, const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::VectorXd>& gust,
                            const Eigen::Ref<const Eigen::VectorXd>& noise) {
  if (i < 0 || i >= size()) throw std::out_of_range("EnvFleet::reset_member: member " + std::to_string(i));
  check_size("EnvFleet::reset_member: length of x (states)", states.cols(), x.size());
  check_size("EnvFleet::reset_member: length of gust (filter states)", n_gust_, gust.size());
  check_size("EnvFleet::reset_member: length of noise (noisy observations)", static_cast<long>(settings_.noisy.size()),
             noise.size());
  states.row(i) = x.transpose();
  gust_state.row(i) = gust.transpose();
  cursor[i] = settings_.noise_block;
  k[i] = 0;
  prev_action.row(i).setZero();
  u_applied.row(i) = settings_.u_trim.transpose();
  wind.row(i).setZero();
  saturated.row(i).setConstant(false);
  EnvCost unused;
  observe(i, noise.data(), nullptr, &obs(i, 0), unused);
}

int EnvFleet::step(const Eigen::Ref<const EnvRows>& actions, const std::vector<char>& active, int limit) {
  const int N = size();
  const EnvFleetSettings& s = settings_;
  check_size("EnvFleet::step: rows of actions (members)", N, actions.rows());
  check_size("EnvFleet::step: columns of actions", 4, actions.cols());
  if (!active.empty()) check_size("EnvFleet::step: length of active (members)", N, static_cast<long>(active.size()));
  for (int i = 0; i < N; ++i) {
    if (!is_active(active, i)) continue;
    for (int j = 0; j < 4; ++j)
      if (!(std::abs(actions(i, j)) <= 1.0)) {  // (also NaN)
        std::ostringstream os;
        os << "action[" << j << "] = " << detail::format_value(actions(i, j)) << " of member " << i
           << " is outside the action space [-1, 1] (the actions are normalised: 1 is the actuator limit about the "
              "trim input)";
        throw std::invalid_argument(os.str());
      }
  }
  if (width() > 0)
    for (int i = 0; i < N; ++i)
      if (is_active(active, i) && cursor[i] >= s.noise_block) return -1;
  // The inputs at the actuators' stops, the draws and the gusts, member by member.
  const int w = width();
  double next[4];
  for (int i = 0; i < N; ++i) {
    if (!is_active(active, i)) continue;
    for (int j = 0; j < 4; ++j) {
      const double u = s.u_trim[j] + actions(i, j) * s.limit[j];
      saturated(i, j) = (u > s.limit[j]) || (u < neg_limit_[j]);
      u_applied(i, j) = std::min(std::max(u, neg_limit_[j]), s.limit[j]);
    }
    if (n_gust_ > 0) {
      const double* row = &block(i, cursor[i] * w);
      s.gusts.step_member(&gust_state(i, 0), row, &wind(i, 0), next);
      for (int j = 0; j < n_gust_; ++j) gust_state(i, j) = next[j];
    }
  }
  previous_ = states;
  batch_.step(u_applied, s.dt, n_gust_ > 0 ? wind : empty_, active);
  const EnvRows& after = batch_.states();
  const int end = std::min(limit, s.n_steps);
  int n_refused = 0;
  float o[kEnvObservations];
  for (int i = 0; i < N; ++i) {
    if (!is_active(active, i)) {
      neg_cost[i] = -std::numeric_limits<double>::infinity();
      rate_term[i] = 0.0;
      terminated(i, 0) = truncated(i, 0) = refused(i, 0) = false;
      continue;
    }
    states.row(i) = after.row(i);
    ++k[i];
    double rate[4];
    for (int j = 0; j < 4; ++j) {
      rate[j] = actions(i, j) - prev_action(i, j);
      prev_action(i, j) = actions(i, j);
    }
    const double* noise = w > 0 ? &block(i, cursor[i] * w + n_gust_) : nullptr;
    if (w > 0) ++cursor[i];
    EnvCost cost;
    observe(i, noise, rate, o, cost);
    // The Box holds every observation of a running episode (envs/bounds.py); one outside
    // it means the integration lost accuracy: the sample is refused as the model refuses
    // a state beyond its bounds.
    const bool failed = batch_.failed()[i] != 0;
    EnvRefusal& why = refusals_[i];
    why = EnvRefusal{};
    bool refuse = failed;
    if (!failed)
      for (int j = 0; j < kEnvObservations; ++j)
        if (!(std::abs(o[j]) <= high[j])) {  // (NaN is outside)
          why.observation = j;
          why.value = o[j];
          refuse = true;
          break;
        }
    refused(i, 0) = refuse;
    if (refuse) {
      ++n_refused;
      states.row(i) = previous_.row(i);  // the observation stays the last one
      neg_cost[i] = -std::numeric_limits<double>::infinity();
      rate_term[i] = 0.0;
      terminated(i, 0) = true;
    } else {
      for (int j = 0; j < kEnvObservations; ++j) obs(i, j) = o[j];
      neg_cost[i] = -cost.cost;
      rate_term[i] = s.action_rate_weight * cost.rate_cost;
      terminated(i, 0) = cost.terminated;
    }
    truncated(i, 0) = k[i] >= end && !terminated(i, 0);
  }
  return n_refused;
}

}  // namespace simmodheli
