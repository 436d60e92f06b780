// The contract every integrator keeps, run by every method (as Drake's GenericIntegratorTest):
// accuracy on problems with a closed form, the order where it applies, what its capabilities
// declare (no evaluation beyond an output it cannot step past), retries after a recoverable
// failure, fatal errors with the cause nested, too many steps, a domain error that every
// retry meets, and reinit. What is particular to one method (CVODE's Jacobian counters,
// ARKODE's input jump, RK4's stability function, ETDRK4's relinearization) stays in its
// own test file. A new method adds one row to kCases.
#include <gtest/gtest.h>

#include <simmodheli/errors.hpp>
#include <simmodheli/numerics/make_integrator.hpp>

#include "support/test_systems.hpp"
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

using namespace simmodheli;

namespace {

/// One method of the suite: its options (tolerances for the error-controlled ones, the step
/// for the fixed-step ones) and what its failures are called.
struct MethodCase {
  const char* label;
  const char* method;          // a name of method_table()
  double rtol, atol;           // with error control
  double step;                 // with fixed steps: max_step
  const char* solver;          // SolverError::solver() and solver_name()
  const char* fatal_function;  // SolverError::function() of a fatal right-hand side
  const char* fatal_flag;      // its flag name (exact), or a part of it
  bool fatal_flag_exact;
  const char* too_much_work;  // the flag of too many steps
  double retry_tolerance;     // of the retried decay against exp(-1)
  double reinit_tolerance;    // of the restarted decay against exp(-0.4)
};

const MethodCase kCases[] = {
    {"bdf", "bdf", 1e-9, 1e-12, 0.0, "CVODE", "CVode", "CV_RHSFUNC_FAIL", true, "CV_TOO_MUCH_WORK", 1e-7, 1e-6},
    {"adams", "adams", 1e-9, 1e-12, 0.0, "CVODE", "CVode", "CV_RHSFUNC_FAIL", true, "CV_TOO_MUCH_WORK", 1e-7, 1e-6},
    {"ark436", "ark436l2sa_erk_6_3_4", 1e-9, 1e-12, 0.0, "ARKODE", "ERKStepEvolve", "RHSFUNC", false,
     "ARK_TOO_MUCH_WORK", 1e-7, 1e-7},
    {"dopri", "dormand_prince_7_4_5", 1e-9, 1e-12, 0.0, "ARKODE", "ERKStepEvolve", "RHSFUNC", false,
     "ARK_TOO_MUCH_WORK", 1e-7, 1e-7},
    {"rk4", "rk4", 0.0, 0.0, 0.01, "RK4", "advance_to", "RK4_RHSFUNC_FAIL", true, "RK4_TOO_MUCH_WORK", 1e-9, 1e-9},
    {"etdrk4", "etdrk4", 0.0, 0.0, 0.01, "ETDRK4", "advance_to", "ETDRK4_RHSFUNC_FAIL", true, "ETDRK4_TOO_MUCH_WORK",
     1e-9, 1e-9},
    {"adaptive_etdrk4", "adaptive_etdrk4", 1e-9, 1e-12, 0.0, "AETDRK4", "advance_to", "AETDRK4_RHSFUNC_FAIL", true,
     "AETDRK4_TOO_MUCH_WORK", 1e-7, 1e-6},
};

IntegratorOptions options_of(const MethodCase& c, double step_scale = 1.0) {
  const MethodInfo& m = method_info(c.method);
  IntegratorOptions o;
  o.method = m.method;
  o.erk_table = m.erk_table;
  if (m.capabilities.error_control) {
    o.rtol = c.rtol;
    o.atol = c.atol;
  }
  if (m.capabilities.fixed_step) o.max_step = c.step * step_scale;
  return o;
}

using simmodheli::test::stiff_matrix;

std::shared_ptr<FunctionOdeSystem> linear2(const Eigen::Matrix2d& A, double* t_max = nullptr) {
  return std::make_shared<FunctionOdeSystem>(
      2,
      [A, t_max](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        if (t_max) *t_max = std::max(*t_max, t);
        d = A * x;
      },
      [A](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J = A; });
}

// x' = -x^2: x = x0 / (1 + x0 t), nonlinear (ETDRK4 is exact on linear systems).
std::shared_ptr<FunctionOdeSystem> riccati() {
  return std::make_shared<FunctionOdeSystem>(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d[0] = -x[0] * x[0]; },
      [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) { J(0, 0) = -2.0 * x[0]; });
}

class IntegratorContract : public ::testing::TestWithParam<MethodCase> {};

}  // namespace

TEST_P(IntegratorContract, DeclaresItsMethodsCapabilities) {
  const MethodCase& c = GetParam();
  auto integ = make_integrator(linear2(stiff_matrix()), 0.0, Eigen::Vector2d(1.0, 0.0), options_of(c));
  EXPECT_STREQ(integ->solver_name(), c.solver);
  const IntegratorCapabilities want = method_info(c.method).capabilities, got = integ->capabilities();
  EXPECT_EQ(got.error_control, want.error_control);
  EXPECT_EQ(got.fixed_step, want.fixed_step);
  EXPECT_EQ(got.dense_output, want.dense_output);
  EXPECT_EQ(got.jacobian, want.jacobian);
  EXPECT_EQ(got.history, want.history);
  EXPECT_EQ(got.max_order, want.max_order);
  EXPECT_EQ(got.stability_limit_detection, want.stability_limit_detection);
  EXPECT_NE(got.error_control, got.fixed_step);  // one or the other chooses the steps
}

TEST_P(IntegratorContract, MatchesTheMatrixExponentialOfAStiffSystem) {
  const MethodCase& c = GetParam();
  const Eigen::Matrix2d A = stiff_matrix();
  const Eigen::Vector2d x0(1.0, 2.0);
  IntegratorOptions o = options_of(c, 0.1);  // the explicit methods' steps inside their stability regions
  o.max_steps = 1000000;
  auto integ = make_integrator(linear2(A), 0.0, x0, o);
  const Eigen::VectorXd t_eval = Eigen::VectorXd::LinSpaced(41, 0.0, 4.0);
  const Solution sol = integ->solve(t_eval);
  ASSERT_TRUE(sol.success) << c.label;
  ASSERT_EQ(sol.x.cols(), 41);
  for (int k = 0; k < t_eval.size(); ++k) {
    const Eigen::Vector2d exact = (A * t_eval[k]).exp() * x0;
    EXPECT_NEAR((sol.x.col(k) - exact).norm(), 0.0, 1e-6 * std::max(1.0, exact.norm()))
        << c.label << " t = " << t_eval[k];
  }
  EXPECT_GT(sol.stats.steps, 10) << c.label;
  EXPECT_GE(sol.stats.rhs_evals, sol.stats.steps) << c.label;
  // solve_steps: every internal step, ending exactly at t_final.
  auto again = make_integrator(linear2(A), 0.0, x0, o);
  const Solution steps = again->solve_steps(0.2);
  ASSERT_TRUE(steps.success) << c.label;
  EXPECT_DOUBLE_EQ(steps.t[steps.t.size() - 1], 0.2) << c.label;
  EXPECT_EQ(steps.t.size(), steps.stats.steps + 1) << c.label;
}

TEST_P(IntegratorContract, OrderOnANonlinearProblem) {
  const MethodCase& c = GetParam();
  const MethodInfo& m = method_info(c.method);
  // The fixed steps from 0.05 (errors 1e-9 to 1e-12, above rounding).
  auto error = [&](double scale, IntegratorStats* stats = nullptr) {
    IntegratorOptions o = options_of(c, 5.0 * scale);
    o.max_steps = 1000000;
    auto integ = make_integrator(riccati(), 0.0, Eigen::VectorXd::Ones(1), o);
    const double x = integ->advance_to(2.0)[0];
    if (stats) *stats = integ->stats();
    return std::abs(x - 1.0 / 3.0);
  };
  IntegratorStats stats;
  const double e = error(1.0, &stats);
  if (m.capabilities.fixed_step) {
    // Halving the step divides the error by 2^4 = 16.
    const double e2 = error(0.5), e3 = error(0.25);
    EXPECT_GT(e / e2, 13.0) << c.label << " " << e << " " << e2;
    EXPECT_LT(e / e2, 19.0) << c.label << " " << e << " " << e2;
    EXPECT_GT(e2 / e3, 14.0) << c.label << " " << e2 << " " << e3;
    EXPECT_LT(e2 / e3, 18.0) << c.label << " " << e2 << " " << e3;
    EXPECT_EQ(stats.last_order, 4) << c.label;
    EXPECT_EQ(stats.steps, 40) << c.label;  // 2 s in equal steps of 0.05
  } else {
    EXPECT_LT(e, 1e-6) << c.label;
    if (m.method == Method::Erk) {
      EXPECT_EQ(stats.last_order, erk_order(m.erk_table)) << c.label;
    }
    EXPECT_GE(stats.last_order, 1) << c.label;
    EXPECT_LE(stats.last_order, m.method == Method::Bdf ? 5 : 12) << c.label;
  }
}

TEST_P(IntegratorContract, EvaluatesNothingBeyondAStopOrAFixedStepsOutput) {
  const MethodCase& c = GetParam();
  double t_max = -1.0;
  auto integ = make_integrator(linear2(stiff_matrix(), &t_max), 0.0, Eigen::Vector2d(1.0, 0.0), options_of(c, 0.1));
  for (int k = 1; k <= 10; ++k) {
    integ->advance_to(0.02 * k, /*stop=*/true);
    EXPECT_EQ(integ->time(), 0.02 * k) << c.label;
    EXPECT_LE(t_max, 0.02 * k) << c.label;
  }
  // Without a stop time only a method with dense output may step past an output time.
  integ->advance_to(0.25);
  if (!integ->capabilities().dense_output) {
    EXPECT_EQ(integ->time(), 0.25) << c.label;
    EXPECT_LE(t_max, 0.25) << c.label;
  }
}

TEST_P(IntegratorContract, ARecoverableFailureIsRetried) {
  const MethodCase& c = GetParam();
  int failures_left = 3;
  auto sys = test::flaky_decay(failures_left, "step too large, try again");
  auto integ = make_integrator(sys, 0.0, Eigen::VectorXd::Ones(1), options_of(c));
  EXPECT_NEAR(integ->advance_to(1.0)[0], std::exp(-1.0), c.retry_tolerance) << c.label;
  EXPECT_EQ(failures_left, 0) << c.label;
  EXPECT_DOUBLE_EQ(integ->time(), 1.0) << c.label;
}

TEST_P(IntegratorContract, AFatalRightHandSideIsASolverErrorWithTheNestedCause) {
  const MethodCase& c = GetParam();
  // (With Adams this needs the wrapper of SUNDIALS 6's fixed-point solve in
  // cvode_integrator.cpp: without it the fatal return was taken for a convergence failure
  // and the run crept toward t = 0.5 until CV_TOO_MUCH_WORK.)
  auto integ = make_integrator(test::decay_exploding_after_05(), 0.0, Eigen::VectorXd::Ones(1), options_of(c));
  try {
    integ->advance_to(1.0);
    FAIL() << "expected SolverError";
  } catch (const SolverError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rotor exploded"), std::string::npos) << what;
    EXPECT_EQ(e.solver(), c.solver);
    EXPECT_EQ(e.cause(), "rotor exploded");
    EXPECT_EQ(e.function(), c.fatal_function);
    if (c.fatal_flag_exact) {
      EXPECT_EQ(e.flag_name(), c.fatal_flag);
    } else {
      EXPECT_NE(e.flag_name().find(c.fatal_flag), std::string::npos) << e.flag_name();
    }
    // The solver's own message.
    EXPECT_FALSE(e.solver_message().empty());
    EXPECT_NE(e.solver_message(), std::string("(no message from ") + c.solver + ")");
    if (std::string(c.solver) == "CVODE") {
      EXPECT_NE(e.solver_message().find("right-hand side"), std::string::npos) << e.solver_message();
      EXPECT_GT(e.t(), 0.4);
    }
    if (!integ->capabilities().error_control) {
      EXPECT_NEAR(e.t(), 0.5, 0.011) << c.label;
    }
    // The user's exception stays reachable as the nested one.
    try {
      std::rethrow_if_nested(e);
      FAIL() << "no nested exception";
    } catch (const std::runtime_error& inner) {
      EXPECT_STREQ(inner.what(), "rotor exploded");
    }
  }
  // The integrator is still usable after re-initialisation... with a fixed system it will
  // fail again past t = 0.5, but integrating up to 0.4 works.
  integ->reinit(0.0, Eigen::VectorXd::Ones(1));
  EXPECT_NEAR(integ->advance_to(0.4)[0], std::exp(-0.4), c.reinit_tolerance) << c.label;
  // With the failure kept in the solution instead.
  integ->reinit(0.0, Eigen::VectorXd::Ones(1));
  const Solution partial = integ->solve(Eigen::Vector3d(0.2, 0.4, 0.8), false);
  EXPECT_FALSE(partial.success) << c.label;
  EXPECT_EQ(partial.t.size(), 2) << c.label;
  EXPECT_NE(partial.message.find("rotor exploded"), std::string::npos) << partial.message;
}

TEST_P(IntegratorContract, ADomainErrorThatEveryRetryMeetsIsReported) {
  // Undefined below x = 0.55 after t = 0.5: every retry fails, and the error says why.
  const MethodCase& c = GetParam();
  IntegratorOptions o = options_of(c);
  if (o.method == Method::Erk || o.method == Method::Adams) {
    o.rtol = 1e-6;
    o.atol = 1e-8;
  }
  auto integ = make_integrator(test::decay_undefined_below_055(), 0.0, Eigen::VectorXd::Ones(1), o);
  try {
    integ->advance_to(1.0);
    FAIL() << "expected SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.solver(), c.solver);
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    if (std::string(c.solver) != "CVODE") {  // the wrappers' retries keep the last failure as the cause
      EXPECT_NE(e.cause().find("non-finite"), std::string::npos) << e.what();
    }
    EXPECT_GT(e.t(), 0.5) << c.label;
    EXPECT_LT(e.t(), 1.0) << c.label;
  }
}

TEST_P(IntegratorContract, TooManyStepsIsASolverError) {
  const MethodCase& c = GetParam();
  IntegratorOptions o = options_of(c);
  if (o.method != Method::Rk4 && o.method != Method::Etdrk4) {  // the default tolerances: 5 steps reach 1e-6
    o.rtol = IntegratorOptions{}.rtol;
    o.atol = IntegratorOptions{}.atol;
  }
  // The error-controlled exponential method integrates this linear problem exactly at any
  // step: its base step bound (as etdrk4's) is what makes the 10,000 steps.
  if (o.method == Method::AdaptiveEtdrk4) o.max_step = 0.01;
  o.max_steps = 5;
  auto integ = make_integrator(linear2(stiff_matrix()), 0.0, Eigen::Vector2d(1.0, 1.0), o);
  try {
    integ->advance_to(100.0);
    FAIL() << "expected SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag_name(), c.too_much_work);
    EXPECT_NE(e.solver_message().find("mxstep"), std::string::npos) << e.solver_message();
  }
  // Non-raising solve gives a partial solution with success = false.
  auto integ2 = make_integrator(linear2(stiff_matrix()), 0.0, Eigen::Vector2d(1.0, 1.0), o);
  Eigen::VectorXd t_eval(3);
  t_eval << 0.0, 1e-6, 100.0;
  const Solution sol = integ2->solve(t_eval, false);
  EXPECT_FALSE(sol.success) << c.label;
  EXPECT_EQ(sol.t.size(), 2) << c.label;
  EXPECT_NE(sol.message.find(c.too_much_work), std::string::npos) << sol.message;
  // And so does one-step mode, which counts the steps itself.
  auto integ3 = make_integrator(linear2(stiff_matrix()), 0.0, Eigen::Vector2d(1.0, 1.0), o);
  const Solution partial = integ3->solve_steps(10.0, false);
  EXPECT_FALSE(partial.success) << c.label;
  EXPECT_NE(partial.message.find(c.too_much_work), std::string::npos) << partial.message;
  // After one-step mode, output times work as before (no stop time is left behind that
  // matters: the next advance goes on to its own output).
  auto integ4 = make_integrator(linear2(stiff_matrix()), 0.0, Eigen::Vector2d(1.0, 1.0), options_of(c, 0.1));
  integ4->solve_steps(0.05);
  EXPECT_DOUBLE_EQ(integ4->time(), 0.05) << c.label;
  const Eigen::Vector2d exact = (stiff_matrix() * 0.5).exp() * Eigen::Vector2d(1.0, 1.0);
  EXPECT_NEAR((integ4->advance_to(0.5) - exact).norm(), 0.0, 1e-6) << c.label;
}

TEST_P(IntegratorContract, ReinitContinuesCountersAndSolution) {
  const MethodCase& c = GetParam();
  const Eigen::Matrix2d A = stiff_matrix();
  IntegratorOptions o = options_of(c, 0.1);
  o.max_steps = 1000000;
  auto integ = make_integrator(linear2(A), 0.0, Eigen::Vector2d(1.0, 0.0), o);
  integ->advance_to(1.0);
  const long steps1 = integ->stats().steps;
  // An "input change": jump the state, restart, continue.
  const Eigen::Vector2d x1 = integ->state() + Eigen::Vector2d(0.5, 0.0);
  integ->reinit(1.0, x1);
  const Eigen::VectorXd& x2 = integ->advance_to(2.0);
  EXPECT_NEAR((x2 - (A * 1.0).exp() * x1).norm(), 0.0, 1e-6) << c.label;
  EXPECT_GT(integ->stats().steps, steps1) << c.label;
  EXPECT_DOUBLE_EQ(integ->time(), 2.0) << c.label;
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, IntegratorContract, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<MethodCase>& info) {
                           return std::string(info.param.label);
                         });
