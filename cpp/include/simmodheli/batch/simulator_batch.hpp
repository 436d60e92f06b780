#pragma once
// N helicopters stepped together under a zero-order hold, for vectorised environments
// (simmodheli.envs): one call advances every member by one sample with its own input
// and wind. Two ways to integrate a sample:
//  * CVODE (the default): each member is a plain Simulator (its own model, CVODE memory
//    and history), so a member's trajectory is bit-identical to that of a Simulator
//    stepped alone with the same inputs;
//  * RungeKutta4: the classical fourth-order Runge-Kutta method with a fixed number of
//    equal substeps per sample, no error control and no history. A held input that
//    jumps at every sample (a learning policy's exploration) breaks CVODE's BDF history
//    each time, and it then takes 10-25 steps per 20 ms sample; RK4 has nothing to
//    rebuild and takes 4 x substeps right-hand sides. It is stable while h |lambda| is
//    within its stability region (|h lambda| < 2.78 on the imaginary axis, 2.79 on the
//    negative real axis): choose substeps from the model's fastest eigenvalue (the rotor
//    and bar modes, about 320 rad/s for the xtreme preset: 4 substeps at 50 Hz give
//    h |lambda| = 1.6).
//  * ETDRK4 (IntegratorOptions::method = Etdrk4, e.g. the "fast" preset): Cox & Matthews'
//    exponential RK4 about each member's Jacobian, with the single-run integrator's rules
//    and kernel (etdrk4_step.hpp): the exact Jacobian and its phi functions taken at the
//    first step after a reset (with the input and wind then held), each sample divided
//    into the fewest equal steps of at most options.max_step (one at 50 Hz for the
//    "fast" preset), and with options.relinearization_threshold > 0 L taken again where
//    the rotor speed has moved. A member's trajectory is that of a Simulator with the
//    same options bit for bit while neither fails (the Simulator retries a failed sample
//    with more steps; the batch ends the member). Members whose first step starts from
//    the same model object, state, input and wind (bit for bit) share one linear part:
//    their L would be equal anyway, so sharing changes no number. linearize_at gives a
//    member the linear part at a point of the caller's instead (e.g. the trim), shared by
//    every member given that model and point: a member so linearised is no longer a
//    Simulator's trajectory bit for bit, but takes no Jacobian of its own.
// A failure does not throw: it marks the member failed, with the message (CVODE's, or
// the model's for RK4 and ETDRK4, or a non-finite state), and the member is left out of
// later steps until it is reset.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "simmodheli/batch/thread_pool.hpp"
#include "simmodheli/numerics/etdrk4_step.hpp"
#include "simmodheli/numerics/rk4_step.hpp"
#include "simmodheli/simulation/simulation.hpp"

namespace simmodheli {

/// The batch's fixed-step method: classical Runge-Kutta, `substeps` equal steps per sample.
struct RungeKutta4 {
  int substeps = 4;
};

/// A batch of N helicopters (members) stepped with one call.
class SimulatorBatch {
 public:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// models: one per member (they may differ in parameters, not in the number of states);
  /// x0: (N, n_states), one initial state per row, at t = 0. options and on_input_change
  /// are those of each member's Simulator (CVODE, ARKODE); with options.method = Etdrk4
  /// the batch's own ETDRK4 members instead (no Simulators; on_input_change is then
  /// immaterial, as it is to ETDRK4). Throws std::invalid_argument naming the bad member
  /// or size.
  SimulatorBatch(std::vector<std::shared_ptr<const Helicopter>> models, const Eigen::Ref<const RowMatrix>& x0,
                 const IntegratorOptions& options = {}, InputChange on_input_change = InputChange::Continue);
  /// The same with the fixed-step RK4 method (substeps >= 1).
  SimulatorBatch(std::vector<std::shared_ptr<const Helicopter>> models, const Eigen::Ref<const RowMatrix>& x0,
                 RungeKutta4 method);

  int size() const { return static_cast<int>(models_.size()); }
  /// Step the members on `threads` worker threads (0: one per hardware thread; 1, the
  /// default: in the calling thread). The members are independent, so the results are
  /// the same bit for bit whatever the count; a step must then not be called from a job
  /// of another ThreadPool (std::logic_error).
  void set_threads(int threads);
  int threads() const { return pool_ ? pool_->size() : 1; }
  int n_states() const { return n_; }
  /// 0 for CVODE and ETDRK4, else the RK4 substeps per sample.
  int rk4_substeps() const { return substeps_; }
  /// Whether the members are the batch's ETDRK4 members.
  bool exponential() const { return exponential_; }
  /// Member i's linear part (ETDRK4; null before its first step after a reset). Members
  /// that share one return the same object.
  const Etdrk4Linear* linear_part(int i) const;

  /// Hold inputs.row(i) (theta0 theta1c theta1s theta0t [rad]) over [t_i, t_i + dt] on
  /// every member i that is active (all if `active` is empty, else active[i] != 0) and
  /// not failed. wind: (N, 3) NED [m/s] held with the inputs, or empty to keep each
  /// member's wind. All arguments are checked before any member moves. A member whose
  /// integration fails is marked failed (failed(), message()); the others go on.
  void step(const Eigen::Ref<const RowMatrix>& inputs, double dt, const Eigen::Ref<const RowMatrix>& wind,
            const std::vector<char>& active = {});

  /// Restart member i at (t, x) with calm air and no failure; with a model, the member
  /// flies that model from now on (e.g. another randomised airframe; with CVODE on a new
  /// Simulator).
  void reset(int i, const Eigen::Ref<const Eigen::VectorXd>& x, double t = 0.0);
  void reset(int i, std::shared_ptr<const Helicopter> model, const Eigen::Ref<const Eigen::VectorXd>& x,
             double t = 0.0);

  /// ETDRK4: member i's linear part (until it is reset or re-linearised) is the exact
  /// Jacobian at (x, u) in calm air and its phi functions, instead of the Jacobian at its
  /// first step: one linear part, computed once, for every member given the same model and
  /// point bit for bit (the last kSharedLinearParts points are kept), so a batch of one
  /// airframe takes no Jacobian per episode and its members share one set of step matrices
  /// (e.g. the trim an environment's episodes start near). Call it after reset(i, ...).
  /// std::logic_error for another method, std::invalid_argument for a bad point.
  void linearize_at(int i, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u);
  static constexpr std::size_t kSharedLinearParts = 8;

  /// The members' states, one row each (a failed member keeps the state where it stopped).
  const RowMatrix& states() const { return states_; }
  /// failed()[i] != 0: member i's integration failed since its last reset.
  const std::vector<char>& failed() const { return failed_; }
  /// The failure message of a failed member (empty otherwise).
  const std::string& message(int i) const;
  double time(int i) const;
  /// Member i's counters: CVODE's, or for RK4 and ETDRK4 the steps and right-hand sides
  /// taken (ETDRK4: and the Jacobians taken for it, shared ones included).
  IntegratorStats stats(int i) const;
  /// Member i's Simulator (CVODE only; std::logic_error for RK4 and ETDRK4).
  const Simulator& member(int i) const;
  const std::shared_ptr<const Helicopter>& model(int i) const;
  const IntegratorOptions& options() const { return options_; }
  InputChange on_input_change() const { return policy_; }

 private:
  struct RkMember {
    Eigen::VectorXd x, x_next;
    Rk4Work work;
    Eigen::Vector3d wind = Eigen::Vector3d::Zero();
    double t = 0.0;
    long steps = 0;
  };
  // An ETDRK4 member: the single-run integrator's system (the same right-hand side and
  // Jacobian), its linear part (shared, read-only while the members step) and work.
  struct ExpMember {
    std::unique_ptr<HelicopterOde> ode;
    const Helicopter* ode_model = nullptr;  // the model ode was made for
    std::shared_ptr<Etdrk4Linear> lin;      // null: taken at the next step
    Eigen::VectorXd x, x_next, n1, s;
    Etdrk4Work work;
    double t = 0.0;
    long steps = 0, jac_evals = 0;
  };
  // A linear part of linearize_at, by model and point.
  struct SharedLinear {
    std::shared_ptr<const Helicopter> model;
    Eigen::VectorXd x;
    Eigen::Vector4d u;
    std::shared_ptr<Etdrk4Linear> lin;
  };
  void init(std::vector<std::shared_ptr<const Helicopter>>& models, const Eigen::Ref<const RowMatrix>& x0);
  void init_exponential(int i, const Eigen::Ref<const Eigen::VectorXd>& x, double t);
  /// Before the members step (in the calling thread): the linear parts of the members
  /// that start an episode, one per distinct (model, state, input, wind), computed on
  /// the workers; the step matrices for this sample's step (of shared linear parts too).
  void prepare_exponential(const Eigen::Ref<const RowMatrix>& inputs, double dt,
                           const Eigen::Ref<const RowMatrix>& wind, const std::vector<char>& active);
  void exp_step(int i, double dt);
  /// lin: the exact Jacobian at (m.t, x) with m's input and wind, and its scheduling
  /// quantities there (std::runtime_error if it is not finite).
  void linearize(ExpMember& m, const Eigen::VectorXd& x, Etdrk4Linear& lin) const;
  void check_member(const char* who, int i) const;
  void rk4_step(int i, const Eigen::Vector4d& u, double dt);
  void advance(int i, const Eigen::Ref<const RowMatrix>& inputs, double dt, const Eigen::Ref<const RowMatrix>& wind);
  std::unique_ptr<ThreadPool> pool_;
  std::vector<std::shared_ptr<const Helicopter>> models_;
  std::vector<std::unique_ptr<Simulator>> members_;  // CVODE
  std::vector<RkMember> rk_;                         // RK4
  std::vector<ExpMember> exp_;                       // ETDRK4
  bool exponential_ = false;
  std::vector<int> fresh_;            // prepare_exponential: the members whose L is taken this step
  std::vector<SharedLinear> shared_;  // linearize_at's
  IntegratorOptions options_;
  InputChange policy_ = InputChange::Continue;
  int substeps_ = 0;
  int n_ = 0;
  RowMatrix states_;
  std::vector<char> failed_;
  std::vector<std::string> messages_;
};

}  // namespace simmodheli
