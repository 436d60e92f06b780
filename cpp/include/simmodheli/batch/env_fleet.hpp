#pragma once
// The Gymnasium environments' step in one call (simmodheli.envs, fleet.py): for N
// helicopters of one environment configuration, the action scaling and the actuators'
// stops, the members' draws of white noise, the Dryden gust filters, the integration of
// the sample (SimulatorBatch), the observation with its noise, the reward's terms, the
// termination, the truncation and the refusal of a sample that leaves the observation
// Box. The per-step arrays of the members live here and Python reads and writes them in
// place (numpy views), so a step makes no temporary arrays on either side.
//
// The arithmetic is that of the former numpy code, operation for operation, on each
// member alone (this file and env_step.cpp are compiled without floating-point
// contraction): cos and sin are the C library's (numpy's on the machines where numpy's
// float64 cos and sin are the C library's); exp of the cost stays with the caller, since
// numpy's own vectorised exp differs from the C library's in the last bit. A member's
// numbers depend only on its own inputs: the vector environment equals its single
// environments bit for bit.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "simmodheli/batch/env_step.hpp"
#include "simmodheli/batch/simulator_batch.hpp"

namespace simmodheli {

/// The configuration of an EnvFleet (envs/config.py, EnvConfig, resolved once).
struct EnvFleetSettings {
  Eigen::Vector4d u_trim = Eigen::Vector4d::Zero();  ///< the action's centre [rad]
  Eigen::Vector4d limit = Eigen::Vector4d::Ones();   ///< the actuator limits [rad], > 0
  double dt = 0.02;                                  ///< the control sample [s]
  int n_steps = 1;                                   ///< samples of an episode
  EnvRows reference;                                 ///< (n_steps + 1, 7): position, velocity, heading
  std::array<int, 12> body{};                        ///< state indices of u v w p q r phi theta psi x y z
  EnvRewardTerms terms;
  double action_rate_weight = 0.0;
  EnvGusts gusts;                 ///< no axes: calm air (the members' wind is left alone)
  std::vector<int> noisy;         ///< observations with sensor noise, ascending
  std::vector<double> noise_std;  ///< their standard deviations
  double noise_clip = 5.0;        ///< the noise is clipped at this many standard deviations
  int noise_block = 64;           ///< noise rows a member draws at once

  /// Every setting once, with its doc: v(name, member pointer, doc). The bindings (the
  /// keyword constructor, the attributes, repr) read it; envs/fleet.py passes each by name.
  template <class Visitor>
  static void fields(Visitor&& v) {
    v("u_trim", &EnvFleetSettings::u_trim, "the action's centre [rad] (4)");
    v("limit", &EnvFleetSettings::limit, "the actuator limits [rad] (4), > 0: the action's scale");
    v("dt", &EnvFleetSettings::dt, "the control sample [s]");
    v("n_steps", &EnvFleetSettings::n_steps, "samples of an episode");
    v("reference", &EnvFleetSettings::reference, "(n_steps + 1, 7): position, velocity (NED), heading");
    v("body", &EnvFleetSettings::body, "the state indices of u v w p q r phi theta psi x y z (12)");
    v("terms", &EnvFleetSettings::terms, "the reward's weights and the termination bounds (EnvRewardTerms)");
    v("action_rate_weight", &EnvFleetSettings::action_rate_weight, "the weight of the action-rate cost");
    v("gusts", &EnvFleetSettings::gusts, "the Dryden gust filters (EnvGusts; None: calm air)");
    v("noisy", &EnvFleetSettings::noisy, "the observations with sensor noise, ascending");
    v("noise_std", &EnvFleetSettings::noise_std, "their standard deviations");
    v("noise_clip", &EnvFleetSettings::noise_clip, "the noise is clipped at this many standard deviations");
    v("noise_block", &EnvFleetSettings::noise_block, "noise rows a member draws at once");
  }
};

/// Why a member's sample was refused (EnvFleet::refusal).
struct EnvRefusal {
  int observation = -1;  ///< the first observation outside the Box, or -1: the integration failed
  float value = 0.0f;    ///< its value
};

class EnvFleet {
 public:
  using Bools = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Counts = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>;
  using Floats = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// The members are those of batch, which must outlive the fleet. high: the observation
  /// Box's upper bounds (the Box is symmetric). std::invalid_argument on a bad setting.
  EnvFleet(SimulatorBatch& batch, EnvFleetSettings settings, const Eigen::Ref<const Eigen::VectorXf>& high);

  int size() const { return static_cast<int>(k.size()); }
  /// Standard normals a member draws per step: the gust filters' states, then the noisy
  /// observations.
  int width() const { return n_gust_ + static_cast<int>(settings_.noisy.size()); }
  const EnvFleetSettings& settings() const { return settings_; }
  SimulatorBatch& batch() { return batch_; }

  /// The members among active (empty: all) whose block of noise rows is used up: the
  /// caller draws them a new block (block's row i, cursor[i] = 0) before the step.
  std::vector<int> exhausted(const std::vector<char>& active) const;

  /// One sample of the members of active (empty: all) with actions (N, 4) in [-1, 1]
  /// (those of the others are not read). Returns -1, changing nothing, if a member's noise
  /// block is used up (exhausted()); else the number of members whose sample was refused
  /// (refusal()). Then per member: obs, neg_cost = -cost (reward = exp(neg_cost) -
  /// rate_term; -inf and 0 for a refused or inactive member: reward 0), terminated and
  /// truncated (false for an inactive member). A refused sample (the integration failed,
  /// or an observation outside the Box) ends the episode at the sample's start: the
  /// member's state and observation stay those before the step. std::invalid_argument
  /// (nothing changed) for an action outside [-1, 1] or not finite.
  int step(const Eigen::Ref<const EnvRows>& actions, const std::vector<char>& active, int limit);

  /// Start member i's episode at state x (the batch's member already reset there) with
  /// the gust filter state gust (dim values) and the first observation's noise (one
  /// standard normal per noisy observation).
  void reset_member(int i, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& gust,
                    const Eigen::Ref<const Eigen::VectorXd>& noise);

  /// Why member i's last sample was refused (valid after a step that counted it).
  const EnvRefusal& refusal(int i) const;

  // The members' arrays, one row per member (read and written in place between steps).
  EnvRows states;               ///< (N, n_states): the state of the last accepted sample
  EnvRows u_applied;            ///< (N, 4): the inputs held [rad], at the stops
  Bools saturated;              ///< (N, 4): which inputs are at a stop
  EnvRows wind;                 ///< (N, 3) NED [m/s], held over the sample
  EnvRows prev_action;          ///< (N, 4)
  EnvRows gust_state;           ///< (N, dim)
  EnvRows block;                ///< (N, noise_block * width): the members' noise rows
  Counts cursor;                ///< (N): the next row of each member's block
  Counts k;                     ///< (N): samples since the episode's start
  Floats obs;                   ///< (N, kEnvObservations): the last returned observations
  Eigen::VectorXf high;         ///< (kEnvObservations): the Box's upper bounds
  Eigen::VectorXd neg_cost;     ///< (N): -cost of the last step
  Eigen::VectorXd rate_term;    ///< (N): action_rate_weight |rate|^2 of the last step
  Bools terminated, truncated;  ///< (N, 1)
  Bools refused;                ///< (N, 1): the last step refused the member's sample

 private:
  bool is_active(const std::vector<char>& active, int i) const { return active.empty() || active[i]; }
  /// Member i's observation (float, with noise) into out from its state and noise row;
  /// with rate, its costs in cost.
  void observe(int i, const double* noise, const double* rate, float* out, EnvCost& cost) const;

  SimulatorBatch& batch_;
  EnvFleetSettings settings_;
  int n_gust_ = 0;
  Eigen::Vector4d neg_limit_;
  EnvRows previous_;  // the states before the step (a refused member goes back)
  EnvRows empty_;     // no wind: the batch keeps each member's
  std::vector<EnvRefusal> refusals_;
};

}  // namespace simmodheli
