// The error-controlled ETDRK4 (numerics/adaptive_exponential_integrator.hpp): exact on a
// linear system with constant forcing in one step an interval, fourth order with the error
// test out of the way and with the steps doubled, the embedded estimate against the true
// error of the second-order solution, the doubled steps' estimate against their true error
// after the collective jumps of sensor noise through an LQ gain, rejection and recovery at a
// sudden input, L taken again where the rejections say it is out of date, the ladder (every
// output a step's end), and every failure path.
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>
#include <simmodheli/errors.hpp>
#include <simmodheli/model/helicopter.hpp>
#include <simmodheli/numerics/make_integrator.hpp>
#include <simmodheli/numerics/phi_functions.hpp>
#include <simmodheli/simulation/accuracy.hpp>

#include <algorithm>
#include <cmath>
#include <vector>
#include <memory>
#include <stdexcept>
#include <string>

#include "support/test_systems.hpp"

using namespace simmodheli;

namespace {

IntegratorOptions aetd(double rtol, double atol, double max_step = 0.0) {
  IntegratorOptions o;
  o.method = Method::AdaptiveEtdrk4;
  o.rtol = rtol;
  o.atol = atol;
  o.max_step = max_step;
  return o;
}

using simmodheli::test::oscillator;

// The stiff nonlinear oscillator of the ETDRK4 tests: x'' = -400 x - 0.5 x' + 30 sin(3x) + cos t + 5 x^2.
void nonlinear(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
  d[0] = x[1];
  d[1] = -400.0 * x[0] - 0.5 * x[1] + 30.0 * std::sin(3.0 * x[0]) + std::cos(t) + 5.0 * x[0] * x[0];
}
void nonlinear_jac(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
  J(0, 1) = 1.0;
  J(1, 0) = -400.0 + 90.0 * std::cos(3.0 * x[0]) + 10.0 * x[0];
  J(1, 1) = -0.5;
}

Eigen::VectorXd tight(FunctionOdeSystem::Rhs f, int n, const Eigen::VectorXd& x0, double t0, double t1) {
  IntegratorOptions o;
  o.rtol = 1e-13;
  o.atol = 1e-15;
  o.max_steps = 10000000;
  auto integ = make_integrator(std::make_shared<FunctionOdeSystem>(n, f), t0, x0, o);
  return integ->advance_to(t1);
}

// Fehlberg 8(7) at rtol 1e-12: the true error of a sample.
IntegratorOptions fehlberg_reference() {
  IntegratorOptions o;
  o.method = Method::Erk;
  o.erk_table = erk_table_from_string("fehlberg_13_7_8");
  o.rtol = 1e-12;
  o.atol = 1e-14;
  o.max_steps = 1000000;
  return o;
}

std::shared_ptr<const Helicopter> dynamic_flapping_helicopter() {
  return std::make_shared<const Helicopter>(HelicopterParameters{},
                                            ModelOptions{FlappingModel::Dynamic, FlybarModel::SecondOrder});
}

}  // namespace

TEST(AdaptiveExponentialIntegrator, ExactInOneStepOnALinearSystemWithConstantForcing) {
  const Eigen::MatrixXd A = oscillator(323.0, 0.017);
  const Eigen::Vector2d b(0.0, 50.0);
  auto sys = std::make_shared<FunctionOdeSystem>(
      2, [&](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d = A * x + b; },
      [&](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J = A; });
  const Eigen::Vector2d x0(0.01, 0.0);
  auto integ = make_integrator(sys, 0.0, x0, aetd(1e-8, 1e-12, 0.02));
  const Eigen::VectorXd x = integ->advance_to(0.1);
  const PhiFunctions p = phi_functions(0.1 * A);
  const Eigen::Vector2d exact = p.phi0 * x0 + 0.1 * p.phi1 * b;
  EXPECT_LT((x - exact).norm(), 1e-12 * exact.norm());
  // N is constant: the estimate is zero to rounding, so every step is a whole base step.
  EXPECT_EQ(integ->stats().steps, 5);
  EXPECT_EQ(integ->stats().error_test_failures, 0);
  EXPECT_EQ(integ->stats().jac_evals, 1);
  EXPECT_STREQ(integ->solver_name(), "AETDRK4");
}

// With a tolerance the error test always passes, the steps are the base steps: ETDRK4's
// fourth order.
TEST(AdaptiveExponentialIntegrator, FourthOrderWithTheErrorTestPassing) {
  const Eigen::VectorXd x0 = Eigen::Vector2d(0.3, 0.0);
  const Eigen::VectorXd ref = tight(nonlinear, 2, x0, 0.0, 1.0);
  double e[3];
  for (int i = 0; i < 3; ++i) {
    const double h = 0.02 / (1 << i);
    AdaptiveExponentialIntegrator integ(std::make_shared<FunctionOdeSystem>(2, nonlinear, nonlinear_jac), 0.0, x0,
                                        aetd(1e3, 1e3, h));
    e[i] = (integ.advance_to(1.0) - ref).norm();
    EXPECT_EQ(integ.stats().steps, static_cast<long>(std::lround(1.0 / h)));
    EXPECT_EQ(integ.stats().error_test_failures, 0);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(e[i] / e[i + 1], 11.0) << e[i] << " " << e[i + 1];
    EXPECT_LT(e[i] / e[i + 1], 22.0) << e[i] << " " << e[i + 1];
  }
}

// Error control with the steps doubled: at tolerances the embedded estimate fails at, every
// sample is a doubled step, and as the tolerance falls (1e-5, 1e-8, 1e-11: 100, 200 and 800
// steps on the ladder) the error falls as the steps' fourth power (measured: 5.7 and 4.1,
// the first raised by the two whole base steps of the loosest run).
TEST(AdaptiveExponentialIntegrator, FourthOrderWithDoubledSteps) {
  const Eigen::VectorXd x0 = Eigen::Vector2d(0.3, 0.0);
  const Eigen::VectorXd ref = tight(nonlinear, 2, x0, 0.0, 1.0);
  double previous_error = 0.0, previous_steps = 0.0;
  for (double tol : {1e-5, 1e-8, 1e-11}) {
    AdaptiveExponentialIntegrator integ(std::make_shared<FunctionOdeSystem>(2, nonlinear, nonlinear_jac), 0.0, x0,
                                        aetd(tol, tol, 0.02));
    long doubled = 0;
    for (int k = 1; k <= 50; ++k) {
      integ.advance_to(0.02 * k);
      doubled += integ.last_step_doubled();
    }
    const double e = (integ.state() - ref).cwiseAbs().maxCoeff();
    const double steps = static_cast<double>(integ.stats().steps);
    EXPECT_GE(doubled, 45) << tol;
    if (previous_error > 0.0) {
      const double order = std::log(previous_error / e) / std::log(steps / previous_steps);
      EXPECT_GT(order, 3.5) << tol << ": " << e << " in " << steps << " steps";
      EXPECT_LT(order, 6.5) << tol << ": " << e << " in " << steps << " steps";
    }
    previous_error = e;
    previous_steps = steps;
  }
}

// One step from a point away from x_L: the estimate is the second-order solution's true
// local error (to within its own higher-order terms), falls with h^3, and bounds the
// fourth-order result's error. (At x_L itself, where L is the Jacobian, it falls faster.)
TEST(AdaptiveExponentialIntegrator, EstimateAgainstTheTrueError) {
  const Eigen::VectorXd x0 = Eigen::Vector2d(0.3, 0.0);
  double previous = 0.0;
  for (double h : {0.01, 0.005, 0.0025}) {
    // L at x0, the step from x1 = x(0.05): the remainder carries (J - L)(x - x_L).
    AdaptiveExponentialIntegrator integ(std::make_shared<FunctionOdeSystem>(2, nonlinear, nonlinear_jac), 0.0, x0,
                                        aetd(1e3, 1e3, 0.05));
    const Eigen::VectorXd x1 = integ.advance_to(0.05);
    integ.reinit(0.05, x1);  // in place: L stays at x0
    const Eigen::VectorXd x4 = integ.advance_to(0.05 + h);
    ASSERT_EQ(integ.stats().jac_evals, 1);
    const Eigen::VectorXd exact = tight(nonlinear, 2, x1, 0.05, 0.05 + h);
    const Eigen::VectorXd est = integ.error_estimate();
    const Eigen::VectorXd x2 = x4 - est;  // the embedded second-order solution
    const double true2 = (x2 - exact).norm(), true4 = (x4 - exact).norm();
    EXPECT_GT(est.norm() / true2, 0.8) << h;
    EXPECT_LT(est.norm() / true2, 1.25) << h;
    EXPECT_LT(true4, 0.2 * est.norm()) << h;
    if (previous > 0.0) {
      EXPECT_GT(previous / est.norm(), 5.0) << h;
      EXPECT_LT(previous / est.norm(), 12.0) << h;
    }
    previous = est.norm();
  }
}

// The helicopter in hover under the default preset, the collective jumping at every 20 ms
// sample by up to 1.5 deg (what the Monte Carlo runs' sensor noise does through the LQ
// gains): the embedded estimate fails at most samples (the coning transients' quadratic
// terms), the doubled steps take them, and the estimate of each sample taken in one doubled
// step (Richardson's at the checks, the calibrated embedded estimates between them) is
// within [0.25, 12] of its true error (Fehlberg 8(7) at rtol 1e-12 from the same point;
// measured 0.35 to 5.1, median 2.3, in 59 of the 60 samples before the calibrated ones;
// docs/integrators.md gives the band on other cases), its median within [0.5, 5].
TEST(AdaptiveExponentialIntegrator, DoubledStepsEstimateAgainstTheTrueErrorAfterCollectiveJumps) {
  const auto heli = dynamic_flapping_helicopter();
  const TrimResult hover = trim(*heli, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  const IntegratorOptions o = accuracy_preset(*heli, Accuracy::Balanced).options;
  ASSERT_EQ(o.method, Method::AdaptiveEtdrk4);
  auto ode = std::make_shared<HelicopterOde>(heli, hover.u);
  AdaptiveExponentialIntegrator integ(ode, 0.0, hover.x, o);
  const IntegratorOptions ref_options = fehlberg_reference();
  std::vector<double> ratios;
  Eigen::VectorXd u = hover.u;
  long failures = 0, doubled = 0, checked = 0;
  for (int k = 0; k < 60; ++k) {
    u[0] = hover.u[0] + 1.5 * M_PI / 180.0 * std::sin(2.3999632 * k);  // golden-angle steps: irregular jumps
    ode->set_input(u);
    integ.rhs_changed();
    const Eigen::VectorXd x0 = integ.state();
    const IntegratorStats before = integ.stats();
    const Eigen::VectorXd x1 = integ.advance_to(0.02 * (k + 1));
    failures += integ.stats().error_test_failures - before.error_test_failures;
    if (!(integ.last_step_doubled() && integ.stats().steps - before.steps == 2)) continue;
    ++doubled;
    checked += integ.last_step_checked();
    auto exact_ode = std::make_shared<HelicopterOde>(heli, u);
    const Eigen::VectorXd exact = make_integrator(exact_ode, 0.02 * k, x0, ref_options)->advance_to(0.02 * (k + 1));
    double est = 0.0, truth = 0.0;
    for (Eigen::Index i = 0; i < x1.size(); ++i) {
      const double w = o.atol_vector[i] + o.rtol * std::max(std::abs(x0[i]), std::abs(x1[i]));
      est = std::max(est, std::abs(integ.error_estimate()[i]) / w);
      truth = std::max(truth, std::abs(x1[i] - exact[i]) / w);
    }
    ratios.push_back(est / truth);
  }
  EXPECT_GE(failures, 3) << "the embedded estimate should fail where the doubling starts";
  EXPECT_GE(doubled, 40) << "most samples should be doubled steps";
  EXPECT_LE(checked, doubled / 2) << "the checks should thin out";
  ASSERT_GE(ratios.size(), 10u) << "too few samples taken in one doubled step";
  std::sort(ratios.begin(), ratios.end());
  EXPECT_GE(ratios.front(), 0.25);
  EXPECT_LE(ratios.back(), 12.0);
  const double median = ratios[ratios.size() / 2];
  EXPECT_GE(median, 0.5);
  EXPECT_LE(median, 5.0);
}

// While the steps are doubled, the one step only checks them, ever further apart: the
// helicopter in hover under the default preset with the collective jumping at every sample
// (as in the test above). Between the checks the halves alone, judged by their embedded
// estimates times calibration(): that estimate against each sample's true error, and
// Richardson's at the checks; then a collective jump inside a sample between two checks
// (rejected there), and a recoverable failure of the right-hand side between two checks (retried, the
// run goes on); the result against a tight run of the same inputs.
TEST(AdaptiveExponentialIntegrator, BetweenChecksTheHalvesAloneCalibrated) {
  const auto heli = dynamic_flapping_helicopter();
  const TrimResult hover = trim(*heli, TrimCondition{});
  ASSERT_TRUE(hover.success) << hover.message;
  const IntegratorOptions o = accuracy_preset(*heli, Accuracy::Balanced).options;
  auto ode = std::make_shared<HelicopterOde>(heli, hover.u);
  bool fail_once = false;
  int throws = 0;
  Eigen::VectorXd u = hover.u, u_jump = hover.u, exact = hover.x;
  double jump_at = INFINITY;  // the input u_jump from then on (inside a sample)
  auto f = [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
    if (fail_once) {
      fail_once = false;
      ++throws;
      throw RecoverableError("a rotor angle beyond its bound");
    }
    ode->set_input(t >= jump_at ? u_jump : u);
    ode->rhs(t, x, d);
  };
  auto jac = [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
    ode->jacobian(t, x, J);
  };
  AdaptiveExponentialIntegrator integ(std::make_shared<FunctionOdeSystem>(heli->n_states(), f, jac), 0.0, hover.x, o);
  const IntegratorOptions ref_options = fehlberg_reference();
  auto norm = [&](const Eigen::VectorXd& e, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    double n = 0.0;
    for (Eigen::Index i = 0; i < e.size(); ++i)
      n = std::max(n, std::abs(e[i]) / (o.atol_vector[i] + o.rtol * std::max(std::abs(a[i]), std::abs(b[i]))));
    return n;
  };
  // The tight run over [t0, t1], across a jump of the input in two pieces, each with its input
  // held: an explicit method's error test cannot step over the jump (its step falls to hmin there).
  auto reference = [&](double t0, const Eigen::VectorXd& x0, double t1) {
    auto held = [&](const Eigen::VectorXd& input) {
      return std::make_shared<FunctionOdeSystem>(
          heli->n_states(),
          [this_ode = ode, input](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
            this_ode->set_input(input);
            this_ode->rhs(t, x, d);
          });
    };
    if (!(jump_at > t0 && jump_at < t1))
      return Eigen::VectorXd(make_integrator(held(u), t0, x0, ref_options)->advance_to(t1));
    const Eigen::VectorXd x_jump = make_integrator(held(u), t0, x0, ref_options)->advance_to(jump_at, true);
    return Eigen::VectorXd(make_integrator(held(u_jump), jump_at, x_jump, ref_options)->advance_to(t1));
  };
  // One sample at the collective theta0 (rad from the hover's): the estimate over the true error
  // (that error, in the error test's norm, in truth_norm).
  double truth_norm = 0.0;
  auto sample = [&](int k, double theta0) {
    u[0] = hover.u[0] + theta0;
    integ.rhs_changed();
    const Eigen::VectorXd x0 = integ.state();
    const Eigen::VectorXd x1 = integ.advance_to(0.02 * (k + 1));
    const Eigen::VectorXd truth = reference(0.02 * k, x0, 0.02 * (k + 1));
    exact = reference(0.02 * k, exact, 0.02 * (k + 1));
    truth_norm = norm(x1 - truth, x0, x1);
    return norm(integ.error_estimate(), x0, x1) / truth_norm;
  };
  auto noise = [](int k) { return 1.5 * M_PI / 180.0 * std::sin(2.3999632 * k); };  // golden-angle steps
  std::vector<double> calibrated_ratios, checked_ratios;
  long doubled = 0;
  for (int k = 0; k < 80; ++k) {
    const IntegratorStats s0 = integ.stats();
    const double ratio = sample(k, noise(k));
    if (!(integ.last_step_doubled() && integ.stats().steps - s0.steps == 2)) continue;
    ++doubled;
    (integ.last_step_checked() ? checked_ratios : calibrated_ratios).push_back(ratio);
  }
  EXPECT_GE(doubled, 70);
  EXPECT_LE(checked_ratios.size(), 25u) << "the checks should thin out";
  EXPECT_GT(integ.calibration(), 0.0);
  EXPECT_LT(integ.calibration(), 1.0);
  // Measured: the calibrated 0.53 to 9.9, median 2.1, in 69 samples; Richardson's 0.35 to 4.6.
  for (auto* r : {&calibrated_ratios, &checked_ratios}) {
    ASSERT_GE(r->size(), 5u);
    std::sort(r->begin(), r->end());
    EXPECT_GE(r->front(), 0.25);
    EXPECT_LE(r->back(), 20.0);
    EXPECT_GE((*r)[r->size() / 2], 0.5);
    EXPECT_LE((*r)[r->size() / 2], 5.0);
  }
  // A collective jump of 3 deg inside a sample between two checks (no step ends there): the
  // calibrated estimate fails, the check rejects, that sample is divided finer. (A jump inside a
  // step breaks every estimate's asymptotics: measured 6 times the tolerance after 8 steps.)
  int k = 80;
  for (; integ.last_step_checked() || !integ.last_step_doubled(); ++k) sample(k, noise(k));
  const IntegratorStats s0 = integ.stats();
  jump_at = 0.02 * k + 0.0131;
  u_jump = u;
  u_jump[0] = hover.u[0] + noise(k) + 3.0 * M_PI / 180.0;
  sample(k, noise(k));
  jump_at = INFINITY;
  EXPECT_GE(integ.stats().error_test_failures, s0.error_test_failures + 1);
  EXPECT_GT(integ.stats().steps, s0.steps + 4);
  EXPECT_LT(truth_norm, 20.0);
  ++k;
  // A recoverable failure between two checks: the sample is retried at a shorter step.
  for (; integ.last_step_checked() || !integ.last_step_doubled(); ++k) sample(k, noise(k));
  fail_once = true;
  sample(k, noise(k));
  EXPECT_EQ(throws, 1);
  for (int j = 1; j <= 10; ++j) sample(k + j, noise(k + j));
  EXPECT_NEAR(integ.time(), 0.02 * (k + 11), 1e-12);
  // The whole run against the tight one (measured: 4.1 times the error test's tolerance after 104 samples).
  EXPECT_LT(norm(integ.state() - exact, exact, exact), 40.0);
}

// A forcing that jumps inside a sample: the step over the jump is rejected and that sample
// divided more finely than the samples before and after it, and the result is accurate.
// (A jump J inside a step needs h <~ tol / J; the ladder ends at H / 2^16, so a tolerance
// far below that is an AETDRK4_ERR_FAILURE, below. A held input changes at a step's end.)
TEST(AdaptiveExponentialIntegrator, RejectsAtASuddenInputAndRecovers) {
  const Eigen::MatrixXd A = oscillator(323.0, 0.05);
  auto f = [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
    d = A * x;
    d[1] += (t >= 0.5031 ? 200.0 : 0.0) + 20.0 * std::sin(3.0 * t) - 5e5 * x[0] * x[0];
  };
  auto jac = [&](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
    J = A;
    J(1, 0) -= 1e6 * x[0];
  };
  const Eigen::VectorXd x0 = Eigen::Vector2d::Zero();
  AdaptiveExponentialIntegrator integ(std::make_shared<FunctionOdeSystem>(2, f, jac), 0.0, x0, aetd(1e-4, 1e-4, 0.02));
  Eigen::VectorXd x = x0;
  long steps[50], rejections[50];
  for (int k = 0; k < 50; ++k) {
    const IntegratorStats s0 = integ.stats();
    x = integ.advance_to(0.02 * (k + 1));
    steps[k] = integ.stats().steps - s0.steps;
    rejections[k] = integ.stats().error_test_failures - s0.error_test_failures;
  }
  const int jump = 25;  // [0.50, 0.52)
  EXPECT_GE(rejections[jump], 1);
  EXPECT_GT(steps[jump], steps[jump - 1]);
  EXPECT_GT(steps[jump], steps[49]);
  EXPECT_EQ(integ.time(), 1.0);
  const Eigen::VectorXd ref = tight(f, 2, x0, 0.0, 1.0);
  EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-3 * ref.cwiseAbs().maxCoeff())
      << x.transpose() << " " << ref.transpose();
}

// L taken at x0 and the solution far from it: rejected twice where L is not the point's,
// L is taken there (more Jacobians than the first), and the run is accurate.
TEST(AdaptiveExponentialIntegrator, TakesLAgainWhereTheRejectionsSayItIsOutOfDate) {
  // x' = -k(y) x with a stiffness that grows 100-fold as y moves from 0 to 1.
  auto f = [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
    d[0] = -(10.0 + 3000.0 * x[1] * x[1]) * (x[0] - std::cos(x[1]));
    d[1] = 1.0;
  };
  auto jac = [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
    J(0, 0) = -(10.0 + 3000.0 * x[1] * x[1]);
    J(0, 1) = -6000.0 * x[1] * (x[0] - std::cos(x[1])) - (10.0 + 3000.0 * x[1] * x[1]) * std::sin(x[1]);
    J(1, 1) = 0.0;
  };
  const Eigen::VectorXd x0 = Eigen::Vector2d(1.0, 0.0);
  AdaptiveExponentialIntegrator integ(std::make_shared<FunctionOdeSystem>(2, f, jac), 0.0, x0, aetd(1e-6, 1e-9, 0.02));
  Eigen::VectorXd x;
  for (int k = 1; k <= 50; ++k) x = integ.advance_to(0.02 * k);
  EXPECT_GT(integ.stats().jac_evals, 1);
  EXPECT_LT(integ.stats().jac_evals, 60);
  const Eigen::VectorXd ref = tight(f, 2, x0, 0.0, 1.0);
  EXPECT_LT(std::abs(x[0] - ref[0]), 1e-5) << x[0] << " " << ref[0];
}

// solve_steps returns the accepted steps; every output time is a step's end.
TEST(AdaptiveExponentialIntegrator, StepsOnTheLadderEndAtTheOutputs) {
  auto sys = std::make_shared<FunctionOdeSystem>(2, nonlinear, nonlinear_jac);
  AdaptiveExponentialIntegrator integ(sys, 0.0, Eigen::Vector2d(0.3, 0.0), aetd(1e-7, 1e-9, 0.02));
  const Solution s = integ.solve_steps(0.1);
  ASSERT_GT(s.t.size(), 6);
  EXPECT_EQ(s.t[s.t.size() - 1], 0.1);
  for (Eigen::Index k = 1; k < s.t.size(); ++k) {
    const double h = s.t[k] - s.t[k - 1];
    const double rung = std::log2(0.02 / h);
    EXPECT_NEAR(rung, std::round(rung), 1e-6) << "step " << h << " is not a rung of 0.02";
  }
  AdaptiveExponentialIntegrator again(sys, 0.0, Eigen::Vector2d(0.3, 0.0), aetd(1e-7, 1e-9, 0.02));
  const Eigen::VectorXd t_eval = Eigen::VectorXd::LinSpaced(6, 0.0, 0.1);
  const Solution o = again.solve(t_eval);
  EXPECT_LT((o.x.col(5) - s.x.col(s.x.cols() - 1)).norm(), 1e-12);
}

TEST(AdaptiveExponentialIntegrator, FailurePaths) {
  auto run = [](std::shared_ptr<OdeSystem> sys, const IntegratorOptions& o, double t1, const std::string& flag,
                const std::string& text) {
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(sys->size(), 1.0);
    AdaptiveExponentialIntegrator integ(std::move(sys), 0.0, x0, o);
    try {
      integ.advance_to(t1);
      ADD_FAILURE() << "no failure, expected " << flag;
    } catch (const SolverError& e) {
      EXPECT_EQ(std::string(e.flag_name()), flag) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    return integ.time();
  };
  // A recoverable failure that a shorter step avoids: retried, and the run goes on.
  int failures = 0;
  auto flaky = std::make_shared<FunctionOdeSystem>(
      1, [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        // Stages beyond t = 0.3 + 1e-3 fail while the step is longer than 0.01.
        if (t > 0.3 + 1e-3 && t < 0.32 && failures < 3) {
          ++failures;
          throw RecoverableError("a rotor angle beyond its bound");
        }
        d[0] = -x[0];
      });
  AdaptiveExponentialIntegrator ok(flaky, 0.0, Eigen::VectorXd::Constant(1, 1.0), aetd(1e-8, 1e-10, 0.02));
  for (int k = 1; k <= 25; ++k) ok.advance_to(0.02 * k);
  EXPECT_EQ(failures, 3);
  EXPECT_NEAR(ok.state()[0], std::exp(-0.5), 1e-8);
  // Non-finite beyond x = 2: the retries fail, the solver's message, left at the last step.
  auto blowup = std::make_shared<FunctionOdeSystem>(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        d[0] = x[0] > 2.0 ? std::nan("") : 1.0 + x[0] * x[0];
      });
  const double t_left = run(blowup, aetd(1e-6, 1e-8, 0.1), 1.0, "AETDRK4_REPTD_RHSFUNC_ERR", "non-finite");
  EXPECT_GT(t_left, 0.0);
  EXPECT_LT(t_left, std::atan(2.0) - M_PI / 4 + 1e-9);
  // A fatal right-hand side, nested.
  auto fatal = std::make_shared<FunctionOdeSystem>(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> d) {
        if (t > 0.05) throw std::runtime_error("model exploded");
        d[0] = 0.0;
      });
  run(fatal, aetd(1e-6, 1e-8, 0.02), 0.1, "AETDRK4_RHSFUNC_FAIL", "model exploded");
  // A non-finite Jacobian names the entry.
  auto badjac = std::make_shared<FunctionOdeSystem>(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> d) { d[0] = 0.0; },
      [](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J(0, 0) = INFINITY; });
  run(badjac, aetd(1e-6, 1e-8, 0.02), 0.1, "AETDRK4_LSETUP_FAIL", "df/dx(0, 0) = inf");
  // A jump of 1e12 in the forcing inside a step: no rung passes the error test.
  auto jump = std::make_shared<FunctionOdeSystem>(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> d) {
        d[0] = t > 0.0123456789 ? 1e12 : 0.0;
      });
  run(jump, aetd(1e-8, 1e-10, 0.02), 0.02, "AETDRK4_ERR_FAILURE", "error test failed");
  // Too many steps between two outputs: a tolerance that needs more than max_steps.
  IntegratorOptions few = aetd(1e-12, 1e-14, 1.0);
  few.max_steps = 3;
  run(std::make_shared<FunctionOdeSystem>(2, nonlinear, nonlinear_jac), few, 1.0, "AETDRK4_TOO_MUCH_WORK", "mxstep");
  // Options: the method must be adaptive_etdrk4; names round-trip.
  IntegratorOptions rk = aetd(1e-6, 1e-8, 0.01);
  rk.method = Method::Etdrk4;
  EXPECT_THROW(AdaptiveExponentialIntegrator(fatal, 0.0, Eigen::VectorXd::Zero(1), rk), std::invalid_argument);
  EXPECT_EQ(method_from_string("adaptive_etdrk4"), Method::AdaptiveEtdrk4);
  EXPECT_EQ(to_string(Method::AdaptiveEtdrk4), "adaptive_etdrk4");
}
