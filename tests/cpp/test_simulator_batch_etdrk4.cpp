// SimulatorBatch's ETDRK4 members (options.method = Etdrk4): each member equals a
// Simulator with the same options bit for bit (the same kernel, etdrk4_step.hpp, on the
// same numbers; test_simulator_batch.cpp steps them through resets and members sitting
// out, and their threads and accuracy), here through the governed rotor speed's
// re-linearisation; members starting from the same point share one linear part without
// any number changing; a failure flags one member.
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>
#include <simmodheli/batch/simulator_batch.hpp>
#include <simmodheli/simulation/accuracy.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "support/batch_members.hpp"

using namespace simmodheli;
using RowMatrix = SimulatorBatch::RowMatrix;

namespace {
std::shared_ptr<const Helicopter> batch_model(double mass = HelicopterParameters{}.mass, ModelOptions opt = {}) {
  HelicopterParameters p;
  p.mass = mass;
  return std::make_shared<const Helicopter>(p, opt);
}
using simmodheli::test::start;
IntegratorOptions etdrk4(const Helicopter& h) {
  IntegratorOptions o = accuracy_preset(h, Accuracy::Fast).options;
  EXPECT_EQ(o.method, Method::Etdrk4);
  return o;
}
using simmodheli::test::input;
std::vector<std::unique_ptr<Simulator>> simulators(const std::vector<std::shared_ptr<const Helicopter>>& models,
                                                   const RowMatrix& x0, const IntegratorOptions& o) {
  std::vector<std::unique_ptr<Simulator>> out;
  for (std::size_t i = 0; i < models.size(); ++i)
    out.push_back(std::make_unique<Simulator>(models[i], x0.row(i).transpose(), 0.0, o, InputChange::Continue));
  return out;
}
}  // namespace

TEST(SimulatorBatchEtdrk4, GovernedRotorSpeedRelinearisesAsASimulator) {
  // The "fast" preset takes L again where the rotor speed has moved (docs/integrators.md):
  // a collective step sags the governed rotor speed, and the batch follows the Simulator's
  // re-linearisations step for step.
  ModelOptions opt;
  opt.rotor_speed = RotorSpeedModel::Governed;
  const auto h = batch_model(HelicopterParameters{}.mass, opt);
  const TrimResult hover = trim(*h, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  const IntegratorOptions o = etdrk4(*h);
  ASSERT_GT(o.relinearization_threshold, 0.0);
  RowMatrix x0(2, h->n_states());
  x0.row(0) = hover.x.transpose();
  x0.row(1) = hover.x.transpose();
  x0(1, rb::U) += 0.5;
  SimulatorBatch batch({h, h}, x0, o);
  auto alone = simulators({h, h}, x0, o);
  RowMatrix U(2, 4);
  for (int k = 0; k < 100; ++k) {
    for (int i = 0; i < 2; ++i) {
      U.row(i) = hover.u.head(4).transpose();
      if (k >= 10) U(i, 0) += 0.06 + 0.02 * i;  // a collective step
    }
    batch.step(U, 0.02, RowMatrix());
    for (int i = 0; i < 2; ++i) {
      alone[i]->step(U.row(i).transpose(), 0.02);
      ASSERT_FALSE(batch.failed()[i]) << batch.message(i);
      ASSERT_EQ(Eigen::VectorXd(batch.states().row(i).transpose()), alone[i]->state()) << "member " << i << " k " << k;
    }
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(batch.stats(i).jac_evals, 1) << "member " << i;
    EXPECT_EQ(batch.stats(i).jac_evals, alone[i]->stats().jac_evals) << "member " << i;
  }
}

TEST(SimulatorBatchEtdrk4, MembersStartingAtOnePointShareTheirLinearPart) {
  const auto h = batch_model();
  const int N = 5;
  RowMatrix x0(N, h->n_states());
  for (int i = 0; i < N; ++i) x0.row(i) = start(*h, 1.0).transpose();
  x0(4, rb::U) = 1.5;  // another state
  std::vector<std::shared_ptr<const Helicopter>> models(N, h);
  models[3] = batch_model();  // another object, equal parameters: not shared
  const IntegratorOptions o = etdrk4(*h);
  SimulatorBatch batch(models, x0, o);
  RowMatrix U(N, 4), W = RowMatrix::Zero(N, 3);
  for (int i = 0; i < N; ++i) U.row(i) = input(0, 0).transpose();
  U(2, 1) += 1e-3;  // another input
  batch.step(U, 0.02, W);
  EXPECT_NE(batch.linear_part(0), nullptr);
  EXPECT_EQ(batch.linear_part(0), batch.linear_part(1));
  for (int i = 2; i < N; ++i) EXPECT_NE(batch.linear_part(0), batch.linear_part(i)) << "member " << i;
  // Sharing changes no number: each member equals a batch of its own, through later steps.
  std::vector<std::unique_ptr<SimulatorBatch>> own;
  for (int i = 0; i < N; ++i) {
    own.push_back(std::make_unique<SimulatorBatch>(std::vector<std::shared_ptr<const Helicopter>>{models[i]},
                                                   RowMatrix(x0.row(i)), o));
    own[i]->step(U.row(i), 0.02, W.row(i));
  }
  for (int k = 1; k < 20; ++k) {
    for (int i = 0; i < N; ++i) {
      U.row(i) = input(i, k).transpose();
      W(i, 0) = 0.3 * std::sin(0.5 * k);
    }
    batch.step(U, 0.02, W);
    for (int i = 0; i < N; ++i) own[i]->step(U.row(i), 0.02, W.row(i));
  }
  for (int i = 0; i < N; ++i)
    EXPECT_EQ(Eigen::VectorXd(batch.states().row(i)), Eigen::VectorXd(own[i]->states().row(0))) << "member " << i;
  // Another sample period: the members' own matrices for the new step, the numbers still a
  // lone batch's.
  batch.step(U, 0.01, W);
  for (int i = 0; i < N; ++i) own[i]->step(U.row(i), 0.01, W.row(i));
  for (int i = 0; i < N; ++i)
    EXPECT_EQ(Eigen::VectorXd(batch.states().row(i)), Eigen::VectorXd(own[i]->states().row(0))) << "member " << i;
}

TEST(SimulatorBatchEtdrk4, FailureFlagsOneMember) {
  const auto h = batch_model();
  RowMatrix x0(3, h->n_states());
  for (int i = 0; i < 3; ++i) x0.row(i) = start(*h, 1.0).transpose();
  SimulatorBatch batch({h, h, h}, x0, etdrk4(*h));
  RowMatrix U(3, 4);
  bool failed = false;
  for (int k = 0; k < 200 && !failed; ++k) {
    for (int i = 0; i < 3; ++i) U.row(i) = input(i, k).transpose();
    U.row(1) << 1.2, 0.9, -0.9, 1.2;  // far beyond any airframe's travel: the helicopter tumbles
    batch.step(U, 0.02, RowMatrix());
    failed = batch.failed()[1];
  }
  ASSERT_TRUE(failed);
  EXPECT_NE(batch.message(1).find("ETDRK4"), std::string::npos) << batch.message(1);
  EXPECT_FALSE(batch.failed()[0] || batch.failed()[2]) << batch.message(0) << batch.message(2);
  const double t1 = batch.time(1);
  batch.step(U, 0.02, RowMatrix());
  EXPECT_EQ(batch.time(1), t1);  // left out until reset
  batch.reset(1, x0.row(1).transpose());
  EXPECT_FALSE(batch.failed()[1]);
  EXPECT_TRUE(batch.message(1).empty());
}
