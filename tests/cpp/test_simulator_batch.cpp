// SimulatorBatch: each member equals a Simulator stepped alone (bit for bit; CVODE and the
// batch's ETDRK4, whose other tests are test_simulator_batch_etdrk4.cpp), members
// may have their own airframes, a solver failure flags one member instead of throwing,
// bad input leaves every member where it was.
#include <gtest/gtest.h>

#include <simmodheli/batch/simulator_batch.hpp>
#include <simmodheli/errors.hpp>
#include <simmodheli/simulation/accuracy.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "support/batch_members.hpp"

using namespace simmodheli;
using RowMatrix = SimulatorBatch::RowMatrix;

namespace {
std::shared_ptr<const Helicopter> model(double mass = xcell60_parameters().mass) {
  HelicopterParameters p = xcell60_parameters();
  p.mass = mass;
  return std::make_shared<const Helicopter>(p);
}
using simmodheli::test::start;
IntegratorOptions fast() {
  IntegratorOptions o;
  o.rtol = 1e-4;
  o.atol = 1e-6;
  return o;
}
using simmodheli::test::input;
}  // namespace

TEST(SimulatorBatch, MembersEqualSimulatorsSteppedAlone) {
  // Members of CVODE (Simulators) and the batch's own ETDRK4 members (the same kernel as the
  // single-run integrator, etdrk4_step.hpp), through members sitting out and a reset on
  // another airframe (an ETDRK4 member then takes its linear part again).
  const int N = 3, steps = 60;
  const double dt = 0.02;
  std::vector<std::shared_ptr<const Helicopter>> models = {model(), model(9.0), model()};
  RowMatrix x0(N, models[0]->n_states());
  for (int i = 0; i < N; ++i) x0.row(i) = start(*models[i], 1.0 + i).transpose();
  const IntegratorOptions exponential = accuracy_preset(*models[0], Accuracy::Fast).options;
  ASSERT_EQ(exponential.method, Method::Etdrk4);
  for (const IntegratorOptions& o : {fast(), exponential}) {
    const bool etdrk4 = o.method == Method::Etdrk4;
    SimulatorBatch batch(models, x0, o, InputChange::Continue);
    ASSERT_EQ(batch.exponential(), etdrk4);
    std::vector<std::unique_ptr<Simulator>> alone;
    for (int i = 0; i < N; ++i)
      alone.push_back(std::make_unique<Simulator>(models[i], x0.row(i).transpose(), 0.0, o, InputChange::Continue));
    RowMatrix U(N, 4), W(N, 3);
    for (int k = 0; k < steps; ++k) {
      if (k == 30) {  // a new episode for member 2 on another airframe
        const Eigen::VectorXd x = start(*models[2], -1.0);
        batch.reset(2, model(8.5), x, 0.6);
        alone[2] = std::make_unique<Simulator>(batch.model(2), x, 0.6, o, InputChange::Continue);
        if (etdrk4) EXPECT_EQ(batch.linear_part(2), nullptr);
      }
      for (int i = 0; i < N; ++i) {
        U.row(i) = input(i, k).transpose();
        W.row(i) = Eigen::RowVector3d(0.5 * std::sin(0.2 * k + i), 0.1 * i, -0.05);
      }
      // Member 1 sits out every third sample (an environment being reset does).
      std::vector<char> active = {1, static_cast<char>(k % 3 != 0), 1};
      batch.step(U, dt, W, active);
      for (int i = 0; i < N; ++i) {
        if (!active[i]) continue;
        alone[i]->set_wind(W.row(i).transpose());
        alone[i]->step(U.row(i).transpose(), dt);
      }
      for (int i = 0; i < N; ++i) {
        ASSERT_FALSE(batch.failed()[i]) << batch.message(i);
        // Bit-identical, not merely close: the same code on the same numbers.
        ASSERT_EQ(Eigen::VectorXd(batch.states().row(i).transpose()), alone[i]->state())
            << to_string(o.method) << " member " << i << " k " << k;
        ASSERT_EQ(batch.time(i), alone[i]->time());
      }
    }
    EXPECT_NEAR(batch.time(0), steps * dt, 1e-12);
    EXPECT_LT(batch.time(1), batch.time(0));
    // The heavier member 1 sinks relative to the others.
    EXPECT_NE(batch.states()(1, rb::Z), batch.states()(0, rb::Z));
    if (!etdrk4) continue;
    for (int i = 0; i < 2; ++i) {  // (member 2's Simulator is new since the reset; the batch counts on)
      EXPECT_EQ(batch.stats(i).steps, alone[i]->stats().steps);
      EXPECT_EQ(batch.stats(i).rhs_evals, alone[i]->stats().rhs_evals);
    }
    EXPECT_EQ(batch.stats(0).steps, steps);  // one step per 20 ms sample
    EXPECT_EQ(batch.stats(2).jac_evals, 2);  // before and after the reset
    EXPECT_THROW(batch.member(0), std::logic_error);
  }
}

TEST(SimulatorBatch, SolverFailureFlagsOneMember) {
  std::vector<std::shared_ptr<const Helicopter>> models = {model(), model()};
  RowMatrix x0(2, models[0]->n_states());
  for (int i = 0; i < 2; ++i) x0.row(i) = start(*models[i], 2.0).transpose();
  IntegratorOptions o = fast();
  o.max_steps = 3;  // a big input jump needs more steps than this within one sample
  SimulatorBatch batch(models, x0, o, InputChange::Restart);
  RowMatrix U(2, 4);
  U.row(0) = Eigen::RowVector4d(0.08, 0.0, 0.0, 0.06);
  U.row(1) = Eigen::RowVector4d(0.3, 0.3, -0.3, 0.3);
  RowMatrix calm;
  bool failed = false;
  for (int k = 0; k < 20 && !failed; ++k) {
    EXPECT_NO_THROW(batch.step(U, 0.5, calm));
    failed = batch.failed()[1] != 0;
  }
  ASSERT_TRUE(failed);
  EXPECT_NE(batch.message(1).find("CVode"), std::string::npos) << batch.message(1);
  EXPECT_TRUE(batch.message(0).empty() == (batch.failed()[0] == 0));
  // A failed member is left out until it is reset; then it runs again.
  const double t1 = batch.time(1);
  batch.step(U, 0.5, calm);
  EXPECT_EQ(batch.time(1), t1);
  batch.reset(1, x0.row(1).transpose());
  EXPECT_EQ(batch.failed()[1], 0);
  EXPECT_TRUE(batch.message(1).empty());
  EXPECT_EQ(batch.time(1), 0.0);
}

TEST(SimulatorBatch, BadInputLeavesEveryMemberWhereItWas) {
  std::vector<std::shared_ptr<const Helicopter>> models = {model(), model()};
  RowMatrix x0(2, models[0]->n_states());
  for (int i = 0; i < 2; ++i) x0.row(i) = start(*models[i], 2.0).transpose();
  SimulatorBatch batch(models, x0, fast());
  RowMatrix U(2, 4), calm;
  U.setConstant(0.05);
  U(1, 2) = std::nan("");
  EXPECT_THROW(batch.step(U, 0.02, calm), std::invalid_argument);
  EXPECT_EQ(batch.time(0), 0.0);
  EXPECT_THROW(batch.step(RowMatrix::Zero(3, 4), 0.02, calm), std::invalid_argument);
  EXPECT_THROW(batch.step(RowMatrix::Zero(2, 4), -1.0, calm), std::invalid_argument);
  EXPECT_THROW(batch.step(RowMatrix::Zero(2, 4), 0.02, RowMatrix::Zero(2, 2)), std::invalid_argument);
  EXPECT_THROW(batch.step(RowMatrix::Zero(2, 4), 0.02, calm, std::vector<char>{1}), std::invalid_argument);
  EXPECT_THROW(batch.reset(2, x0.row(0).transpose()), std::out_of_range);
  EXPECT_THROW(SimulatorBatch({}, RowMatrix(0, 22)), std::invalid_argument);
  EXPECT_THROW(SimulatorBatch(models, RowMatrix::Zero(1, 22)), std::invalid_argument);
  auto small = std::make_shared<const Helicopter>(xcell60_parameters(),
                                                  ModelOptions{FlappingModel::QuasiSteady, FlybarModel::None});
  EXPECT_THROW(batch.reset(0, small, Eigen::VectorXd::Zero(small->n_states())), std::invalid_argument);
  // A member reset with another airframe gets a new Simulator of it.
  batch.reset(0, model(10.0), x0.row(0).transpose());
  EXPECT_EQ(batch.model(0)->parameters().mass, 10.0);
}

TEST(SimulatorBatch, FixedStepMethodsFollowATightCvodeRun) {
  // Inputs that jump at every 50 Hz sample, as a learning policy's: RK4 with 4 substeps
  // (h |lambda| = 1.6 for the fastest rotor/bar mode) and ETDRK4 with one step a sample
  // (the "fast" preset) stay close to CVODE at tight tolerances.
  const int steps = 50;
  const double dt = 0.02;
  std::vector<std::shared_ptr<const Helicopter>> models = {model(), model(9.0)};
  RowMatrix x0(2, models[0]->n_states());
  for (int i = 0; i < 2; ++i) x0.row(i) = start(*models[i], 1.0 + i).transpose();
  SimulatorBatch rk(models, x0, RungeKutta4{4});
  EXPECT_EQ(rk.rk4_substeps(), 4);
  SimulatorBatch exp(models, x0, accuracy_preset(*models[0], Accuracy::Fast).options);
  IntegratorOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-12;
  SimulatorBatch ref(models, x0, tight, InputChange::Restart);
  RowMatrix U(2, 4), W(2, 3);
  double err = 0.0, err_exp = 0.0, span = 0.0;
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < 2; ++i) {
      U.row(i) = input(i, k).transpose();
      W.row(i) = Eigen::RowVector3d(0.5 * std::sin(0.2 * k + i), 0.1 * i, -0.05);
    }
    rk.step(U, dt, W);
    exp.step(U, dt, W);
    ref.step(U, dt, W);
    ASSERT_FALSE(rk.failed()[0] || rk.failed()[1]) << rk.message(0) << rk.message(1);
    ASSERT_FALSE(exp.failed()[0] || exp.failed()[1]) << exp.message(0) << exp.message(1);
    err = std::max(err, (rk.states().leftCols(12) - ref.states().leftCols(12)).cwiseAbs().maxCoeff());
    err_exp = std::max(err_exp, (exp.states().leftCols(12) - ref.states().leftCols(12)).cwiseAbs().maxCoeff());
    span = std::max(span, (ref.states().leftCols(12) - x0.leftCols(12)).cwiseAbs().maxCoeff());
  }
  EXPECT_NEAR(rk.time(0), steps * dt, 1e-12);
  EXPECT_EQ(rk.stats(0).rhs_evals, 4 * 4 * steps);
  EXPECT_GT(span, 0.05);
  EXPECT_LT(err, 1e-3) << "span " << span;
  EXPECT_EQ(exp.stats(0).rhs_evals, 4 * steps);
  // One ETDRK4 step a sample integrates the held input's jump through the four stages of its
  // remainder over the whole 20 ms (RK4: 5 ms substeps): 2.3e-3 measured.
  EXPECT_LT(err_exp, 5e-3) << "span " << span;
  // Reset with another airframe, and a member reset mid-run equals a fresh batch.
  rk.reset(1, model(10.0), x0.row(1).transpose());
  SimulatorBatch fresh({model(), model(10.0)}, x0, RungeKutta4{4});
  rk.step(U, dt, W, {0, 1});
  fresh.step(U, dt, W, {0, 1});
  EXPECT_EQ(Eigen::VectorXd(rk.states().row(1)), Eigen::VectorXd(fresh.states().row(1)));
  EXPECT_THROW(rk.member(0), std::logic_error);
}

TEST(SimulatorBatch, RungeKutta4BeyondItsStabilityLimitFailsOneMember) {
  // One substep of 20 ms: h |lambda| = 6.4 for the rotor modes, far outside RK4's region.
  std::vector<std::shared_ptr<const Helicopter>> models = {model(), model()};
  RowMatrix x0(2, models[0]->n_states());
  for (int i = 0; i < 2; ++i) x0.row(i) = start(*models[i], 2.0).transpose();
  SimulatorBatch rk(models, x0, RungeKutta4{1});
  SimulatorBatch ok(models, x0, RungeKutta4{4});
  RowMatrix U(2, 4), calm;
  U.row(0) = Eigen::RowVector4d(0.08, 0.0, 0.0, 0.06);
  U.row(1) = Eigen::RowVector4d(0.1, 0.02, -0.02, 0.07);
  for (int k = 0; k < 100 && !rk.failed()[1]; ++k) {
    EXPECT_NO_THROW(rk.step(U, 0.02, calm));
    ok.step(U, 0.02, calm);
  }
  ASSERT_TRUE(rk.failed()[1]);
  EXPECT_NE(rk.message(1).find("RungeKutta4"), std::string::npos) << rk.message(1);
  EXPECT_FALSE(ok.failed()[1]) << ok.message(1);
  EXPECT_THROW(SimulatorBatch(models, x0, RungeKutta4{0}), std::invalid_argument);
}

// Stepped on a thread pool, the members are the serial batch's bit for bit (RK4, CVODE and
// ETDRK4, whose new episodes take their linear parts on the workers).
TEST(SimulatorBatch, ThreadsGiveTheSameMembers) {
  const int n = 9;
  std::vector<std::shared_ptr<const Helicopter>> models;
  RowMatrix x0(n, model()->n_states());
  for (int i = 0; i < n; ++i) {
    models.push_back(model(8.0 + 0.1 * i));
    x0.row(i) = start(*models.back(), 0.5 * i).transpose();
  }
  for (int substeps : {4, 0, -1}) {  // -1: ETDRK4
    auto make = [&] {
      return substeps > 0    ? SimulatorBatch(models, x0, RungeKutta4{substeps})
             : substeps == 0 ? SimulatorBatch(models, x0, fast())
                             : SimulatorBatch(models, x0, accuracy_preset(*models[0], Accuracy::Fast).options);
    };
    SimulatorBatch serial = make(), threaded = make();
    threaded.set_threads(3);
    EXPECT_EQ(threaded.threads(), 3);
    RowMatrix u(n, 4), wind = RowMatrix::Zero(n, 3);
    for (int k = 0; k < 10; ++k) {
      if (k == 5)  // new episodes
        for (int i = 0; i < n; i += 2) {
          serial.reset(i, x0.row(i).transpose());
          threaded.reset(i, x0.row(i).transpose());
        }
      for (int i = 0; i < n; ++i) {
        u.row(i) = input(i, k).transpose();
        wind(i, 0) = 0.5 * std::sin(0.4 * k + i);
      }
      std::vector<char> active(n, 1);
      active[k % n] = 0;  // one member sits out each step
      serial.step(u, 0.02, wind, active);
      threaded.step(u, 0.02, wind, active);
      ASSERT_TRUE(serial.states() == threaded.states()) << "substeps " << substeps << ", step " << k;
    }
  }
  SimulatorBatch b(models, x0, RungeKutta4{4});
  EXPECT_THROW(b.set_threads(-1), std::invalid_argument);
  b.set_threads(1);
  EXPECT_EQ(b.threads(), 1);
}
