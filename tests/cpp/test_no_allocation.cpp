// The right-hand side Helicopter::derivatives<double> does not allocate: 100 calls for
// each of the 6 flapping/bar combinations and with a variable rotor speed, at a hover-like and a forward-flight state,
// with exactly 0 heap allocations; nor do the fixed-step integrators' samples in a
// Simulator after the first. Deterministic and untimed.
//
// This is its own executable (simmodheli_no_allocation_tests): it replaces operator
// new/delete and the malloc family (Eigen allocates through malloc) for the whole
// process, which must not leak into the other tests. Counting is on only inside the
// measured window. With SIMMODHELI_ALLOC_BACKTRACE=1 in the environment every counted
// allocation prints a backtrace to stderr, to find where it comes from.
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>
#include <simmodheli/batch/env_fleet.hpp>
#include <simmodheli/batch/simulator_batch.hpp>
#include <simmodheli/model/helicopter.hpp>
#include <simmodheli/simulation/accuracy.hpp>
#include <simmodheli/numerics/make_integrator.hpp>
#include <simmodheli/simulation/simulation.hpp>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <tuple>

#include "support/allocation_counter.hpp"

using namespace simmodheli;

namespace {

/// Allocations counted during `calls` calls of f (after one uncounted warm-up call).
template <class F>
long allocations(F&& f, int calls = 100) {
  f();
  const auto [news, mallocs] = alloc_counter::count([&] {
    for (int i = 0; i < calls; ++i) f();
  });
  return news + mallocs;
}

}  // namespace

TEST(AllocationCounter, SeesOperatorNewAndMalloc) {
  // The counter itself works: one new and one malloc (as Eigen does) per call.
  const long n = allocations([] {
    int* volatile p = new int(1);
    delete p;
    void* volatile q = std::malloc(64);
    std::free(q);
    Eigen::VectorXd v(50);  // Eigen's heap storage goes through malloc
    v.setZero();
  });
  EXPECT_EQ(n, 300);
  // Allocations made inside libsimmodheli are seen too (the constructor, compiled in the
  // library, fills the vectors of state and input names).
  const long in_library = allocations([] { const Helicopter h(xcell60_parameters()); }, 1);
  EXPECT_GT(in_library, 0);
}

class NoAllocation : public ::testing::TestWithParam<std::tuple<FlappingModel, FlybarModel, RotorSpeedModel>> {};

std::string option_name(const ::testing::TestParamInfo<NoAllocation::ParamType>& info) {
  static const char* const flap[] = {"DynamicFlapping", "QuasiSteadyFlapping"};
  static const char* const bar[] = {"SecondOrderBar", "FirstOrderBar", "NoBar"};
  static const char* const speed[] = {"", "_Governed", "_Throttle", "_Free"};
  return std::string(flap[static_cast<int>(std::get<0>(info.param))]) + "_" +
         bar[static_cast<int>(std::get<1>(info.param))] + speed[static_cast<int>(std::get<2>(info.param))];
}

TEST_P(NoAllocation, DerivativesDoNotAllocate) {
  ModelOptions opt;
  opt.flapping = std::get<0>(GetParam());
  opt.flybar = std::get<1>(GetParam());
  opt.rotor_speed = std::get<2>(GetParam());
  const Helicopter h(xcell60_parameters(), opt);
  const int n = h.n_states();

  Eigen::VectorXd hover = Eigen::VectorXd::Zero(n);
  hover[rb::Z] = -10.0;
  Eigen::VectorXd forward = Eigen::VectorXd::Zero(n);
  forward.head(12) << 10.0, 0.2, 0.5, 0.02, 0.03, -0.01, -0.03, -0.05, 0.3, 50.0, 3.0, -50.0;
  for (int i = 12; i < n; ++i) forward[i] = 0.01 * ((i % 3) - 1) + 0.005;
  if (h.variable_rotor_speed()) hover[h.rotor_speed_offset()] = forward[h.rotor_speed_offset()] = 160.0;
  Eigen::VectorXd u_hover(h.n_inputs()), u_forward(h.n_inputs());
  u_hover.head(4) << 0.09, 0.0, 0.0, 0.05;
  u_forward.head(4) << 0.08, 0.01, -0.02, 0.06;
  if (h.n_inputs() > 4) u_hover[4] = u_forward[4] = 0.6;

  Eigen::VectorXd xdot = Eigen::VectorXd::Zero(n);
  StateVector<double> xdot_fixed(n);
  double sink = 0.0;
  const long a_hover = allocations([&] {
    h.derivatives<double>(hover, u_hover, xdot);
    sink += xdot[0];
  });
  const long a_forward = allocations([&] {
    h.derivatives<double>(forward, u_forward, xdot);
    sink += xdot[0];
  });
  // The fixed-capacity state vector the library uses internally, as output.
  const long a_fixed = allocations([&] {
    h.derivatives<double>(forward, u_forward, xdot_fixed);
    sink += xdot_fixed[0];
  });
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(a_hover, 0) << "allocations in 100 calls at the hover-like state";
  EXPECT_EQ(a_forward, 0) << "allocations in 100 calls at the forward-flight state";
  EXPECT_EQ(a_fixed, 0) << "allocations in 100 calls with a StateVector<double> output";
}

INSTANTIATE_TEST_SUITE_P(AllOptions, NoAllocation,
                         ::testing::Combine(::testing::Values(FlappingModel::Dynamic, FlappingModel::QuasiSteady),
                                            ::testing::Values(FlybarModel::SecondOrder, FlybarModel::FirstOrder,
                                                              FlybarModel::None),
                                            ::testing::Values(RotorSpeedModel::Constant)),
                         option_name);
INSTANTIATE_TEST_SUITE_P(RotorSpeed, NoAllocation,
                         ::testing::Combine(::testing::Values(FlappingModel::Dynamic, FlappingModel::QuasiSteady),
                                            ::testing::Values(FlybarModel::SecondOrder, FlybarModel::None),
                                            ::testing::Values(RotorSpeedModel::Governed, RotorSpeedModel::Throttle,
                                                              RotorSpeedModel::Free)),
                         option_name);

// The allocations of 100 right-hand-side evaluations at (x, u); the output must be finite.
static long rhs_allocations(const Helicopter& h, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  Eigen::VectorXd xdot = Eigen::VectorXd::Zero(h.n_states());
  double sink = 0.0;
  const long a = allocations([&] {
    h.derivatives<double>(x, u, xdot);
    sink += xdot[0];
  });
  EXPECT_TRUE(std::isfinite(sink));
  return a;
}

TEST(NoAllocationGround, DerivativesInContactDoNotAllocate) {
  // The ground option with every skid point pressed in and sliding, ground effect active.
  for (RotorSpeedModel rs : {RotorSpeedModel::Constant, RotorSpeedModel::Governed}) {
    ModelOptions opt;
    opt.ground = true;
    opt.rotor_speed = rs;
    const HelicopterParameters p = xcell60_parameters();
    const Helicopter h(p, opt);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
    x.head(12) << 0.3, -0.2, 0.05, 0.02, -0.03, 0.1, 0.01, -0.008, 0.4, 0.0, 0.0, -p.gear_z + 0.008;
    if (h.variable_rotor_speed()) x[h.rotor_speed_offset()] = 160.0;
    Eigen::VectorXd u(h.n_inputs());
    u << 0.03, 0.01, -0.015, 0.05;
    EXPECT_EQ(rhs_allocations(h, x, u), 0) << "allocations in 100 calls on the ground";
  }
}

TEST(NoAllocationServos, DerivativesWithServosDoNotAllocate) {
  // The servos with the travel and rate limits active (a command beyond the travel, a
  // servo at its rate limit), alone and with the governor.
  for (RotorSpeedModel rs : {RotorSpeedModel::Constant, RotorSpeedModel::Governed}) {
    ModelOptions opt;
    opt.servos = true;
    opt.rotor_speed = rs;
    const HelicopterParameters p = xcell60_parameters();
    const Helicopter h(p, opt);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
    x.head(12) << 3.0, 0.2, 0.5, 0.02, 0.03, -0.01, -0.03, -0.05, 0.3, 50.0, 3.0, -50.0;
    if (h.variable_rotor_speed()) x[h.rotor_speed_offset()] = 160.0;
    const int so = h.servo_offset();
    x.segment(so, 4) << 0.09, 0.01, -0.05, 0.05;
    x.segment(so + 4, 4) << 0.0, 0.1, p.servo_rate_limit, 0.0;
    Eigen::VectorXd u(h.n_inputs());
    u << 2.0 * p.limit_theta0, 0.01, 0.05, 0.05;
    EXPECT_EQ(rhs_allocations(h, x, u), 0) << "allocations in 100 calls with servos";
  }
}

TEST(NoAllocationInflow, DynamicInflowDoesNotAllocate) {
  // Both dynamic inflow models, alone and with ground effect and the governor: hover, forward
  // flight and a descent through the blend (where the uniform row inverts the quasi-steady
  // inflow by an iteration), and the exact Jacobian.
  for (InflowModel m : {InflowModel::DynamicUniform, InflowModel::PittPeters}) {
    for (bool rich : {false, true}) {
      ModelOptions opt;
      opt.inflow = m;
      opt.ground = rich;
      if (rich) opt.rotor_speed = RotorSpeedModel::Governed;
      const Helicopter h(HelicopterParameters{}, opt);
      for (double w : {0.0, 3.0}) {
        Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
        x.head(12) << 6.0 * (w == 0.0), 0.2, w, 0.02, 0.03, -0.01, -0.03, -0.05, 0.3, 50.0, 3.0, rich ? -0.9 : -50.0;
        for (int i = 12; i < 22; ++i) x[i] = 0.01 * ((i % 3) - 1) + 0.005;
        if (h.variable_rotor_speed()) x[h.rotor_speed_offset()] = 160.0;
        x[h.inflow_offset()] = 0.04;
        Eigen::VectorXd u(h.n_inputs());
        u << 0.09, 0.01, -0.015, 0.05;
        EXPECT_EQ(rhs_allocations(h, x, u), 0)
            << enum_name(m) << (rich ? " with ground and governor" : "") << " w = " << w;
      }
    }
  }
}

TEST(NoAllocationFixedStep, SimulatorStepsDoNotAllocateAfterTheFirst) {
  // The fixed-step presets' samples in a Simulator: ETDRK4 ("fast": its Jacobian and phi
  // functions are taken at the first step, then every step is matrix-vector products into
  // work vectors sized once) and the classical RK4, each sample a new held input.
  const auto h = std::make_shared<const Helicopter>(xcell60_parameters(),
                                                    ModelOptions{FlappingModel::Dynamic, FlybarModel::SecondOrder});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(h->n_states());
  x[0] = 1.0;
  Eigen::VectorXd u(h->n_inputs());
  u << 0.1, 0.0, 0.0, 0.05;
  for (Method m : {Method::Etdrk4, Method::Rk4}) {
    IntegratorOptions o = accuracy_preset(*h, Accuracy::Fast).options;
    o.method = m;
    if (m == Method::Rk4) o.max_step = 0.7 / h->parameters().mr_omega;
    Simulator sim(h, x, 0.0, o, InputChange::Continue);
    int k = 0;
    EXPECT_EQ(allocations([&] {
                u[1] = 1e-3 * ((++k) % 3);
                sim.step(u, 0.02);
              }),
              0)
        << to_string(m) << ": allocations in 100 samples";
  }
  // With the governed rotor speed, "fast" tests the rotor speed at every step for a new
  // Jacobian (docs/integrators.md): the test allocates nothing (Omega stays within 3 % here).
  const auto g = std::make_shared<const Helicopter>(
      xcell60_parameters(), ModelOptions{FlappingModel::Dynamic, FlybarModel::SecondOrder, RotorSpeedModel::Governed});
  const TrimResult hover = trim(*g, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  const Eigen::VectorXd xg = hover.x;
  u = hover.u;
  const IntegratorOptions o = accuracy_preset(*g, Accuracy::Fast).options;
  ASSERT_GT(o.relinearization_threshold, 0.0);
  Simulator sim(g, xg, 0.0, o, InputChange::Continue);
  int k = 0;
  EXPECT_EQ(allocations([&] {
              u[1] = 1e-3 * ((++k) % 3);
              sim.step(u, 0.02);
            }),
            0)
      << "etdrk4 with a governed rotor speed: allocations in 100 samples";
  EXPECT_EQ(sim.stats().jac_evals, 1);
}

// Every method of method_table() (part of the integrator contract, test_integrator_contract.cpp):
// the intervals between output times after the first allocate nothing.
class NoAllocationIntegrator : public ::testing::TestWithParam<std::string> {};

TEST_P(NoAllocationIntegrator, IntervalsAfterTheFirstDoNotAllocate) {
  const MethodInfo& m = method_info(GetParam());
  IntegratorOptions o;
  o.method = m.method;
  o.erk_table = m.erk_table;
  if (m.capabilities.fixed_step) o.max_step = 0.004;
  Eigen::Matrix2d A;
  A << -1.0, 5.0, -5.0, -1.0;
  auto sys = std::make_shared<FunctionOdeSystem>(
      2,
      [A](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d.noalias() = A * x; },
      [A](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J = A; });
  auto integ = make_integrator(sys, 0.0, Eigen::Vector2d(1.0, 0.0), o);
  double t = 0.0;
  for (bool stop : {true, false}) {
    const long n = allocations([&] {
      t += 0.02;
      integ->advance_to(t, stop);
    });
    EXPECT_EQ(n, 0) << GetParam() << " stop " << stop;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, NoAllocationIntegrator,
                         ::testing::Values("bdf", "adams", "rk4", "etdrk4", "ark436l2sa_erk_6_3_4", "fehlberg_13_7_8"));

TEST(NoAllocationBatch, Etdrk4BatchStepsDoNotAllocateAfterTheFirst) {
  // The batch's ETDRK4 members (the vector environment's default): after the first step,
  // which takes each member's Jacobian and phi functions, every step with new inputs and
  // winds is matrix-vector products into work vectors sized once.
  const auto h = std::make_shared<const Helicopter>(HelicopterParameters{});
  const int N = 4;
  SimulatorBatch::RowMatrix x0 = SimulatorBatch::RowMatrix::Zero(N, h->n_states());
  for (int i = 0; i < N; ++i) {
    x0(i, rb::Z) = -20.0;
    x0(i, rb::U) = 0.5 * i;
  }
  SimulatorBatch batch(std::vector<std::shared_ptr<const Helicopter>>(N, h), x0,
                       accuracy_preset(*h, Accuracy::Fast).options);
  ASSERT_TRUE(batch.exponential());
  SimulatorBatch::RowMatrix u(N, 4), wind = SimulatorBatch::RowMatrix::Zero(N, 3);
  for (int i = 0; i < N; ++i) u.row(i) << 0.1, 0.0, 0.0, 0.05;
  const std::vector<char> active = {1, 1, 0, 1}, every;
  batch.step(u, 0.02, wind);  // every member's first step: its Jacobian and phi functions
  int k = 0;
  EXPECT_EQ(allocations([&] {
              ++k;
              u(0, 1) = 1e-3 * (k % 3);
              wind(1, 0) = 0.1 * (k % 5);
              batch.step(u, 0.02, wind, k % 2 ? active : every);
            }),
            0)
      << "allocations in 100 batch steps";
  for (int i = 0; i < N; ++i) EXPECT_FALSE(batch.failed()[i]) << batch.message(i);
}

TEST(NoAllocationEnvFleet, StepsDoNotAllocate) {
  // The environments' step (EnvFleet): the inputs at the stops, the noise rows, a gust
  // filter, the batch's ETDRK4 sample about a shared linear part (linearize_at), the
  // observation with noise and the reward's terms: nothing allocated after the first step.
  const auto h = std::make_shared<const Helicopter>(HelicopterParameters{},
                                                    ModelOptions{FlappingModel::Dynamic, FlybarModel::SecondOrder});
  const TrimResult hover = trim(*h, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  const int N = 4;
  const SimulatorBatch::RowMatrix x0 = hover.x.transpose().replicate(N, 1);
  IntegratorOptions o = accuracy_preset(*h, Accuracy::Fast).options;
  o.max_step = 0.01;  // two steps a 20 ms sample, as the environments take
  SimulatorBatch batch(std::vector<std::shared_ptr<const Helicopter>>(N, h), x0, o);
  EnvFleetSettings s;
  s.u_trim = hover.u;
  s.limit = Eigen::Vector4d::Constant(0.14);
  s.n_steps = 1000;
  s.reference = EnvRows::Zero(s.n_steps + 1, 7);
  for (int r = 0; r < 12; ++r) s.body[r] = r;  // u v w p q r phi theta psi x y z lead the state
  EnvGustAxis axis;
  axis.F[0][0] = 0.9;
  axis.L[0][0] = 0.1;
  axis.C[0] = 1.0;
  s.gusts.axes = {axis};
  s.noisy = {0, 5};
  s.noise_std = {0.01, 0.02};
  EnvFleet fleet(batch, s, Eigen::VectorXf::Constant(kEnvObservations, 1e6f));
  for (int i = 0; i < N; ++i) {
    batch.reset(i, hover.x);
    batch.linearize_at(i, hover.x, hover.u);
    fleet.reset_member(i, hover.x, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2));
  }
  for (Eigen::Index j = 0; j < fleet.block.size(); ++j) fleet.block.data()[j] = 0.5 * std::sin(0.7 * j);
  EnvRows a = EnvRows::Zero(N, 4);
  const std::vector<char> every;
  int k = 0;
  auto sample = [&] {
    ++k;
    a(0, 1) = 0.01 * (k % 3);
    a(2, 0) = -0.02 * (k % 5);
    if (fleet.step(a, every, s.n_steps) < 0) {  // the noise rows used up: the caller's new block
      fleet.cursor.setZero();
      fleet.step(a, every, s.n_steps);
    }
  };
  sample();  // the first: the shared linear part's step matrices
  EXPECT_EQ(allocations(sample), 0) << "allocations in 100 environment steps";
  for (int i = 0; i < N; ++i) EXPECT_FALSE(fleet.refused(i, 0)) << batch.message(i);
  EXPECT_EQ(fleet.k[0], 102);  // one, a warm-up and 100 counted
}

// 50 samples to take L and the rungs in use, then 100 that must not allocate; the stats before them.
template <class F>
IntegratorStats settle_then_expect_no_allocation(const Simulator& sim, F&& sample, const char* what) {
  for (int i = 0; i < 50; ++i) sample();
  const IntegratorStats before = sim.stats();
  EXPECT_EQ(allocations(sample), 0) << what << ": allocations in 100 samples";
  return before;
}

TEST(NoAllocationAdaptiveExponential, StepsDoNotAllocateOnceTheRungsAreTaken) {
  // The error-controlled ETDRK4: a step allocates only where L is taken or a rung's phi
  // functions are first needed; after 50 samples of the cycle of held inputs, 100 more
  // allocate nothing (the counters say that no L and no rung was new in them), and so do the
  // doubled steps (below).
  const auto h = std::make_shared<const Helicopter>(HelicopterParameters{},
                                                    ModelOptions{FlappingModel::Dynamic, FlybarModel::SecondOrder});
  const TrimResult hover = trim(*h, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  Eigen::VectorXd u = hover.u;
  IntegratorOptions o = accuracy_preset(*h, Accuracy::Fast).options;
  o.method = Method::AdaptiveEtdrk4;
  Simulator sim(h, hover.x, 0.0, o, InputChange::Continue);
  int k = 0;
  auto sample = [&] {
    u[1] = hover.u[1] + 2e-3 * ((++k) % 3);
    sim.step(u, 0.02);
  };
  const IntegratorStats before = settle_then_expect_no_allocation(sim, sample, "adaptive_etdrk4");
  EXPECT_EQ(sim.stats().jac_evals, before.jac_evals);
  EXPECT_EQ(sim.stats().linear_solver_setups, before.linear_solver_setups);
  EXPECT_GE(sim.stats().steps, before.steps + 101);  // at least one step a sample
  // The default preset under collective jumps of up to 1.5 deg a sample (sensor noise through
  // an LQ gain): the embedded estimate fails and the steps are doubled, checked by the one step
  // ever further apart (the halves alone between the checks); after 50 samples, 100 more
  // allocate nothing.
  const AccuracyPreset balanced = accuracy_preset(*h, Accuracy::Balanced);
  ASSERT_EQ(balanced.options.method, Method::AdaptiveEtdrk4);
  Simulator noisy(h, hover.x, 0.0, balanced.options, balanced.on_input_change);
  auto jump = [&] {
    u[0] = hover.u[0] + 0.026 * std::sin(2.3999632 * (++k % 7));
    noisy.step(u, 0.02);
  };
  const IntegratorStats start = settle_then_expect_no_allocation(noisy, jump, "adaptive_etdrk4, doubled steps");
  EXPECT_GE(noisy.stats().steps, start.steps + 150);  // at least half of them doubled
}
