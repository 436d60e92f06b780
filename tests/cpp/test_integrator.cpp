// The integrators (CVODE BDF and Adams, ARKODE explicit Runge-Kutta): CVODE's Jacobian counters, every
// ARKODE table against the matrix exponential, stability-limit detection, an input jump, option
// validation. What every method does alike (failures, retries, too many steps, reinit) is the
// contract suite's (test_integrator_contract.cpp).
#include <gtest/gtest.h>

#include <simmodheli/errors.hpp>
#include <simmodheli/numerics/make_integrator.hpp>

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "support/test_systems.hpp"

using namespace simmodheli;

namespace {

using simmodheli::test::stiff_matrix;

std::shared_ptr<FunctionOdeSystem> linear_system(const Eigen::Matrix2d& A, bool with_jacobian) {
  FunctionOdeSystem::Jacobian jac = nullptr;
  if (with_jacobian)
    jac = [A](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J = A; };
  return std::make_shared<FunctionOdeSystem>(
      2, [A](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d = A * x; }, jac);
}

}  // namespace

TEST(Integrator, StiffLinearSystemMatchesMatrixExponential) {
  const Eigen::Matrix2d A = stiff_matrix();
  for (bool with_jac : {true, false}) {
    IntegratorOptions opts;
    opts.rtol = 1e-10;
    opts.atol = 1e-12;
    Eigen::Vector2d x0(1.0, 2.0);
    CvodeIntegrator integ(linear_system(A, with_jac), 0.0, x0, opts);
    Eigen::VectorXd t_eval = Eigen::VectorXd::LinSpaced(41, 0.0, 4.0);
    Solution sol = integ.solve(t_eval);
    ASSERT_TRUE(sol.success);
    ASSERT_EQ(sol.x.cols(), 41);
    for (int k = 0; k < t_eval.size(); ++k) {
      const Eigen::Vector2d exact = (A * t_eval[k]).exp() * x0;
      EXPECT_NEAR((sol.x.col(k) - exact).norm(), 0.0, 1e-8 * std::max(1.0, exact.norm()))
          << "t = " << t_eval[k] << " jacobian " << with_jac;
    }
    if (with_jac) {
      EXPECT_GT(sol.stats.jac_evals, 0);
      EXPECT_EQ(sol.stats.rhs_evals_for_jacobian, 0);  // exact Jacobian: no difference quotients
    } else {
      EXPECT_GT(sol.stats.rhs_evals_for_jacobian, 0);
    }
    EXPECT_GT(sol.stats.steps, 10);
    EXPECT_GT(sol.stats.rhs_evals, sol.stats.steps);
  }
}

TEST(Integrator, NonFiniteDerivativeIsReported) {
  auto sys = std::make_shared<FunctionOdeSystem>(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> d) {
        d[0] = t > 0.2 ? std::nan("") : 1.0;
      });
  CvodeIntegrator integ(sys, 0.0, Eigen::VectorXd::Zero(1));
  try {
    integ.advance_to(1.0);
    FAIL() << "expected SolverError";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

TEST(Integrator, BadArgumentsAreRefusedWithTheirValues) {
  auto sys = linear_system(stiff_matrix(), true);
  IntegratorOptions opts;
  opts.rtol = -1.0;
  try {
    CvodeIntegrator integ(sys, 0.0, Eigen::Vector2d(1.0, 0.0), opts);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rtol = -1"), std::string::npos) << e.what();
  }
  try {
    CvodeIntegrator integ(sys, 0.0, Eigen::Vector3d(1.0, 0.0, 0.0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 2, got 3"), std::string::npos) << e.what();
  }
  CvodeIntegrator integ(sys, 0.0, Eigen::Vector2d(1.0, 0.0));
  integ.advance_to(1.0);
  EXPECT_THROW(integ.advance_to(0.5), std::invalid_argument);
  Eigen::VectorXd bad_t(2);
  bad_t << 2.0, 1.5;
  EXPECT_THROW(integ.solve(bad_t), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// The other methods behind the same interface: CVODE's Adams and BDF options, ARKODE's
// explicit Runge-Kutta tables.

namespace {

// A lightly damped oscillator like the bar's mode (-5.5 +- 323j rad/s) beside a slow one.
Eigen::Matrix4d oscillatory_matrix() {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.block<2, 2>(0, 0) << -5.5, 323.0, -323.0, -5.5;
  A.block<2, 2>(2, 2) << -0.5, 2.0, -2.0, -0.5;
  Eigen::Matrix4d V;
  V << 1.0, 0.2, 0.0, 0.1, 0.0, 1.0, 0.3, 0.0, 0.1, 0.0, 1.0, 0.2, 0.0, 0.1, 0.0, 1.0;
  return V * A * V.inverse();
}

std::shared_ptr<FunctionOdeSystem> linear4(const Eigen::Matrix4d& A) {
  return std::make_shared<FunctionOdeSystem>(
      4, [A](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d = A * x; },
      [A](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J = A; });
}

IntegratorOptions erk(ErkTable t, double rtol, double atol) {
  IntegratorOptions o;
  o.method = Method::Erk;
  o.erk_table = t;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

}  // namespace

TEST(Integrator, EveryMethodMatchesTheMatrixExponential) {
  const Eigen::Matrix4d A = oscillatory_matrix();
  const Eigen::Vector4d x0(1.0, -0.5, 0.3, 2.0);
  std::vector<IntegratorOptions> all;
  for (ErkTable t :
       {ErkTable::HeunEuler_2_1_2, ErkTable::BogackiShampine_4_2_3, ErkTable::Zonneveld_5_3_4, ErkTable::CashKarp_6_4_5,
        ErkTable::Fehlberg_6_4_5, ErkTable::DormandPrince_7_4_5, ErkTable::Verner_8_5_6, ErkTable::Fehlberg_13_7_8,
        ErkTable::Ark324L2SA_4_2_3, ErkTable::Ark436L2SA_6_3_4})
    // (Heun-Euler's error estimate is first order: (h w)^2 ~ rtol, so rtol 1e-9 would
    // take millions of steps.)
    all.push_back(erk(t, erk_order(t) <= 2 ? 1e-7 : erk_order(t) <= 3 ? 1e-9 : 1e-10, 1e-12));
  IntegratorOptions adams;
  adams.method = Method::Adams;
  adams.rtol = 1e-10;
  adams.atol = 1e-12;
  all.push_back(adams);
  IntegratorOptions bdf2;
  bdf2.max_order = 2;
  bdf2.rtol = 1e-10;
  bdf2.atol = 1e-12;
  all.push_back(bdf2);
  IntegratorOptions sld;
  sld.stability_limit_detection = true;
  sld.rtol = 1e-10;
  sld.atol = 1e-12;
  all.push_back(sld);
  for (const IntegratorOptions& o : all) {
    const std::string what = to_string(o.method) + (o.method == Method::Erk ? " " + to_string(o.erk_table) : "") +
                             " q<=" + std::to_string(o.max_order);
    IntegratorOptions oo = o;
    oo.max_steps = 1000000;  // the low orders need many steps at these tolerances
    auto integ = make_integrator(linear4(A), 0.0, x0, oo);
    EXPECT_STREQ(integ->solver_name(), o.method == Method::Erk ? "ARKODE" : "CVODE") << what;
    const Eigen::VectorXd t_eval = Eigen::VectorXd::LinSpaced(11, 0.0, 0.5);
    const Solution sol = integ->solve(t_eval);
    ASSERT_TRUE(sol.success) << what;
    // The low orders accumulate their local errors over the 80 periods of the fast mode.
    const bool low = (o.method == Method::Erk && erk_order(o.erk_table) <= 3) || (o.max_order > 0 && o.max_order <= 3);
    const double bound = low ? 3e4 * o.rtol : o.rtol > 1e-10 ? 2e-6 : 2e-7;
    for (int k = 0; k < t_eval.size(); ++k)
      EXPECT_NEAR((sol.x.col(k) - (A * t_eval[k]).exp() * x0).norm(), 0.0, bound) << what << " t = " << t_eval[k];
    if (o.method != Method::Bdf) {
      EXPECT_EQ(sol.stats.jac_evals, 0) << what;
      EXPECT_EQ(sol.stats.linear_solver_setups, 0) << what;
    }
    if (o.method == Method::Erk) EXPECT_EQ(sol.stats.last_order, erk_order(o.erk_table)) << what;
    if (o.max_order > 0) EXPECT_LE(sol.stats.last_order, o.max_order) << what;
    // solve_steps: every internal step, ending exactly at t_final.
    auto again = make_integrator(linear4(A), 0.0, x0, oo);
    const Solution steps = again->solve_steps(0.2);
    ASSERT_TRUE(steps.success) << what;
    EXPECT_DOUBLE_EQ(steps.t[steps.t.size() - 1], 0.2) << what;
    EXPECT_EQ(steps.t.size(), steps.stats.steps + 1) << what;
  }
}

TEST(Integrator, StabilityLimitDetectionLowersTheBdfOrderOnALightlyDampedMode) {
  // BDF3..5 are unstable near the imaginary axis: on the 323 rad/s mode at loose tolerances
  // CVODE's detection has to step in.
  const Eigen::Matrix4d A = oscillatory_matrix();
  IntegratorOptions o;
  o.rtol = 1e-4;
  o.atol = 1e-6;
  o.stability_limit_detection = true;
  auto integ = make_integrator(linear4(A), 0.0, Eigen::Vector4d(1.0, 0.0, 0.5, 0.0), o);
  integ->advance_to(3.0);
  EXPECT_GT(integ->stats().stability_order_reductions, 0);
  IntegratorOptions plain = o;
  plain.stability_limit_detection = false;
  auto other = make_integrator(linear4(A), 0.0, Eigen::Vector4d(1.0, 0.0, 0.5, 0.0), plain);
  other->advance_to(3.0);
  EXPECT_EQ(other->stats().stability_order_reductions, 0);
}

TEST(Integrator, ErkGoesOnExactlyAcrossAJumpOfTheRightHandSide) {
  // x' = -x + u with u jumping from 0 to 1 at t = 1 (a zero-order hold): stopping at the
  // jump and calling rhs_changed() is exact and goes on with the step size, where a restart
  // creeps up again from the solver's first-step estimate.
  auto run = [](bool restart) {
    auto u = std::make_shared<double>(0.0);
    auto sys = std::make_shared<FunctionOdeSystem>(1, [u](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                                          Eigen::Ref<Eigen::VectorXd> d) { d[0] = -x[0] + *u; });
    auto integ = std::make_unique<ErkIntegrator>(sys, 0.0, Eigen::VectorXd::Ones(1),
                                                 erk(ErkTable::Ark436L2SA_6_3_4, 1e-9, 1e-12));
    integ->advance_to(1.0, /*stop=*/true);
    EXPECT_DOUBLE_EQ(integ->time(), 1.0);
    *u = 1.0;
    if (restart)
      integ->reinit(integ->time(), integ->state());
    else
      integ->rhs_changed();
    const long before = integ->stats().steps;
    const double x2 = integ->advance_to(2.0, true)[0];
    EXPECT_NEAR(x2, 1.0 + (std::exp(-1.0) - 1.0) * std::exp(-1.0), 1e-8) << "restart " << restart;
    return integ->stats().steps - before;
  };
  const long kept = run(false), restarted = run(true);
  EXPECT_LT(kept, restarted);
}

TEST(Integrator, MethodOptionsAreValidatedByName) {
  auto sys = linear_system(stiff_matrix(), true);
  auto message = [&](const IntegratorOptions& o) {
    try {
      make_integrator(sys, 0.0, Eigen::Vector2d(1.0, 0.0), o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  IntegratorOptions o;
  o.max_order = 6;
  EXPECT_NE(message(o).find("max_order = 6"), std::string::npos) << message(o);
  o.max_order = 0;
  o.method = Method::Adams;
  o.stability_limit_detection = true;
  EXPECT_NE(message(o).find("stability_limit_detection"), std::string::npos) << message(o);
  o.stability_limit_detection = false;
  o.max_order = 13;
  EXPECT_NE(message(o).find("max_order = 13"), std::string::npos) << message(o);
  EXPECT_THROW(method_from_string("rk45"), std::invalid_argument);
  EXPECT_EQ(erk_table_from_string("dormand_prince_7_4_5"), ErkTable::DormandPrince_7_4_5);
  EXPECT_NE(std::string([] {
              try {
                erk_table_from_string("dopri");
              } catch (const std::invalid_argument& e) {
                return std::string(e.what());
              }
              return std::string();
            }())
                .find("ark436l2sa_erk_6_3_4"),
            std::string::npos);
  IntegratorOptions bdf;
  EXPECT_THROW(ErkIntegrator(sys, 0.0, Eigen::Vector2d(1.0, 0.0), bdf), std::invalid_argument);
  EXPECT_THROW(CvodeIntegrator(sys, 0.0, Eigen::Vector2d(1.0, 0.0), erk(ErkTable::Verner_8_5_6, 1e-6, 1e-8)),
               std::invalid_argument);
}
