// The exponential integrator (numerics/exponential_integrator.hpp) and its phi functions
// (numerics/phi_functions.hpp): the phi functions against the exponential of the
// augmented matrix, exactness on linear systems with constant forcing, fourth order on a
// nonlinear one, the frozen Jacobian (exact or by differences), the equal division of every
// output interval, and the failure paths and option checks.
#include <gtest/gtest.h>

#include <simmodheli/errors.hpp>
#include <simmodheli/numerics/make_integrator.hpp>
#include <simmodheli/numerics/phi_functions.hpp>

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <complex>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "support/test_systems.hpp"

using namespace simmodheli;

namespace {

IntegratorOptions etd(double max_step) {
  IntegratorOptions o;
  o.method = Method::Etdrk4;
  o.max_step = max_step;
  return o;
}

// exp([[M, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]) holds phi_0..phi_3(M) in its
// first block row (Sidje 1998; Al-Mohy & Higham 2011): Eigen's Pade scaling and squaring.
Eigen::MatrixXd augmented_phi(const Eigen::MatrixXd& M, int k) {
  const Eigen::Index n = M.rows();
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(4 * n, 4 * n);
  Z.topLeftCorner(n, n) = M;
  for (int j = 0; j < 3; ++j) Z.block(j * n, (j + 1) * n, n, n).setIdentity();
  const Eigen::MatrixXd E = Z.exp();
  return E.block(0, k * n, n, n);
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

using simmodheli::test::oscillator;

}  // namespace

TEST(PhiFunctions, MatchTheAugmentedExponential) {
  std::mt19937 gen(7);
  std::normal_distribution<double> g;
  Eigen::MatrixXd R(6, 6);
  for (Eigen::Index i = 0; i < R.size(); ++i) R.data()[i] = g(gen);
  // A random matrix, a defective one (a Jordan block: no eigenvector basis) and zero; the
  // stiff oscillator below is checked against its closed form instead.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, 3);
  J << -1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0;
  for (const Eigen::MatrixXd& M :
       {Eigen::MatrixXd(0.7 * R), Eigen::MatrixXd(4.0 * J), Eigen::MatrixXd(Eigen::MatrixXd::Zero(4, 4))}) {
    const PhiFunctions p = phi_functions(M);
    const Eigen::MatrixXd* got[4] = {&p.phi0, &p.phi1, &p.phi2, &p.phi3};
    for (int k = 0; k < 4; ++k) EXPECT_LT(rel(*got[k], augmented_phi(M, k)), 1e-12) << "phi_" << k << " of\n" << M;
    EXPECT_LT(rel(p.half_phi0, augmented_phi(0.5 * M, 0)), 1e-12);
    EXPECT_LT(rel(p.half_phi1, augmented_phi(0.5 * M, 1)), 1e-12);
  }
  // A stiff oscillator at the step of "fast" (h w = 6.5, a 1-norm of 2000 before balancing),
  // in closed form: a 2 x 2 matrix with eigenvalues z, conj(z) has phi_k(M) = a I + b M with
  // a + b z = phi_k(z) (Cayley-Hamilton), phi_k(z) from its definition.
  const Eigen::MatrixXd Mo = 0.02 * oscillator(323.0, 0.017);
  const std::complex<double> zo(Mo.trace() / 2.0, std::sqrt(Mo.determinant() - Mo.trace() * Mo.trace() / 4.0));
  auto phi_z = [](std::complex<double> z, int k) {
    std::complex<double> p = std::exp(z), term = 1.0;
    for (int j = 0; j < k; ++j) {
      p = (p - term) / z;  // phi_{j+1} = (phi_j - 1/j!) / z
      term /= static_cast<double>(j + 1);
    }
    return p;
  };
  auto closed = [&](const Eigen::MatrixXd& M, std::complex<double> z, int k) {
    const std::complex<double> f = phi_z(z, k);
    const double b = f.imag() / z.imag(), a = f.real() - b * z.real();
    return Eigen::MatrixXd(a * Eigen::MatrixXd::Identity(2, 2) + b * M);
  };
  const PhiFunctions po = phi_functions(Mo);
  const Eigen::MatrixXd* got_o[4] = {&po.phi0, &po.phi1, &po.phi2, &po.phi3};
  for (int k = 0; k < 4; ++k) EXPECT_LT(rel(*got_o[k], closed(Mo, zo, k)), 1e-12) << "oscillator phi_" << k;
  EXPECT_LT(rel(po.half_phi0, closed(0.5 * Mo, 0.5 * zo, 0)), 1e-12);
  EXPECT_LT(rel(po.half_phi1, closed(0.5 * Mo, 0.5 * zo, 1)), 1e-12);
  // The scalar case in closed form: phi_1(z) = (e^z - 1) / z, phi_2 = (e^z - 1 - z) / z^2.
  const double z = -3.0;
  const PhiFunctions s = phi_functions(Eigen::MatrixXd::Constant(1, 1, z));
  EXPECT_NEAR(s.phi1(0, 0), std::expm1(z) / z, 1e-15);
  EXPECT_NEAR(s.phi2(0, 0), (std::expm1(z) - z) / (z * z), 1e-15);
}

TEST(PhiFunctions, RefuseABadMatrixByName) {
  try {
    phi_functions(Eigen::MatrixXd::Zero(2, 3));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 x 3"), std::string::npos) << e.what();
  }
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2, 2);
  M(1, 0) = std::nan("");
  try {
    phi_functions(M);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("M(1, 0)"), std::string::npos) << e.what();
  }
}

// x' = A x + b: the remainder N = b is constant and ETDRK4 is exact for any step, however
// stiff or oscillatory A (here the bar mode in five 20 ms steps, 6.5 rad a step).
TEST(ExponentialRk4Integrator, ExactOnALinearSystemWithConstantForcing) {
  const Eigen::MatrixXd A = oscillator(323.0, 0.017);
  const Eigen::Vector2d b(0.0, 50.0);
  auto sys = std::make_shared<FunctionOdeSystem>(
      2, [&](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d = A * x + b; },
      [&](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J = A; });
  const Eigen::Vector2d x0(0.01, 0.0);
  ExponentialRk4Integrator integ(sys, 0.0, x0, etd(0.02));
  const Eigen::VectorXd x = integ.advance_to(0.1);
  // Exact: x(t) = e^{At} x0 + t phi_1(At) b.
  const PhiFunctions p = phi_functions(0.1 * A);
  const Eigen::Vector2d exact = p.phi0 * x0 + 0.1 * p.phi1 * b;
  EXPECT_LT((x - exact).norm(), 1e-12 * exact.norm()) << x.transpose() << " vs " << exact.transpose();
  EXPECT_EQ(integ.stats().steps, 5);
  EXPECT_EQ(integ.stats().rhs_evals, 20);
  EXPECT_EQ(integ.stats().jac_evals, 1);
  EXPECT_STREQ(integ.solver_name(), "ETDRK4");
}

// A nonlinear oscillator with a stiff linear part, x'' = -w^2 x - c x' + eps sin(x) + cos(t):
// the error falls 16-fold when the step halves, with L at the start (not along the solution).
TEST(ExponentialRk4Integrator, IsFourthOrderOnANonlinearSystem) {
  auto f = [](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
    d[0] = x[1];
    d[1] = -400.0 * x[0] - 0.5 * x[1] + 30.0 * std::sin(3.0 * x[0]) + std::cos(t) + 5.0 * x[0] * x[0];
  };
  auto run = [&](double h, Method m) {
    IntegratorOptions o = etd(h);
    o.method = m;
    if (m == Method::Bdf) {
      o.rtol = 1e-12;
      o.atol = 1e-14;
      o.max_step = 0.0;
    }
    auto sys = std::make_shared<FunctionOdeSystem>(2, f);
    auto integ = make_integrator(sys, 0.0, Eigen::Vector2d(0.3, 0.0), o);
    return Eigen::VectorXd(integ->advance_to(1.0));
  };
  const Eigen::VectorXd ref = run(0.0, Method::Bdf);
  const double e1 = (run(0.02, Method::Etdrk4) - ref).norm();
  const double e2 = (run(0.01, Method::Etdrk4) - ref).norm();
  const double e3 = (run(0.005, Method::Etdrk4) - ref).norm();
  EXPECT_GT(e1 / e2, 11.0) << e1 << " " << e2;
  EXPECT_LT(e1 / e2, 22.0) << e1 << " " << e2;
  EXPECT_GT(e2 / e3, 12.0) << e2 << " " << e3;
  EXPECT_LT(e2 / e3, 20.0) << e2 << " " << e3;
  EXPECT_LT(e1, 1e-3);
}

// Without an exact Jacobian the linear part comes from forward differences, counted apart;
// the result matches the exact-Jacobian run to the differences' accuracy.
TEST(ExponentialRk4Integrator, DifferenceQuotientsWithoutAJacobian) {
  const Eigen::MatrixXd A = oscillator(200.0, 0.05);
  auto rhs = [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
    d = A * x;
    d[1] += 100.0 * x[0] * x[0] + std::sin(5.0 * t);
  };
  auto jac = [&](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) {
    J = A;
    J(1, 0) += 200.0 * x[0];
  };
  const Eigen::Vector2d x0(0.05, 1.0);
  ExponentialRk4Integrator exact(std::make_shared<FunctionOdeSystem>(2, rhs, jac), 0.0, x0, etd(0.01));
  ExponentialRk4Integrator diff(std::make_shared<FunctionOdeSystem>(2, rhs), 0.0, x0, etd(0.01));
  const Eigen::VectorXd xe = exact.advance_to(0.5), xd = diff.advance_to(0.5);
  EXPECT_LT((xe - xd).norm(), 1e-6 * xe.norm());
  EXPECT_EQ(diff.stats().rhs_evals_for_jacobian, 3);  // f(x0) and one column each
  EXPECT_EQ(exact.stats().rhs_evals_for_jacobian, 0);
  // L is df/dx at the first step's point.
  Eigen::Matrix2d J0 = A;
  J0(1, 0) += 200.0 * x0[0];
  EXPECT_LT((exact.linear_part() - J0).norm(), 1e-14 * J0.norm());
  EXPECT_LT((diff.linear_part() - J0).norm(), 1e-6 * J0.norm());
}

// A restart in place keeps L; a restart at a new point takes it there at the next step.
TEST(ExponentialRk4Integrator, RelinearizesOnlyAtANewPoint) {
  auto sys = std::make_shared<FunctionOdeSystem>(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) { d[0] = -x[0] * x[0]; },
      [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) { J(0, 0) = -2.0 * x[0]; });
  ExponentialRk4Integrator integ(sys, 0.0, Eigen::VectorXd::Constant(1, 1.0), etd(0.1));
  EXPECT_EQ(integ.linear_part().size(), 0);  // before the first step
  integ.advance_to(0.5);
  EXPECT_EQ(integ.stats().jac_evals, 1);
  EXPECT_DOUBLE_EQ(integ.linear_part()(0, 0), -2.0);
  integ.reinit(integ.time(), integ.state());
  integ.advance_to(1.0);
  EXPECT_EQ(integ.stats().jac_evals, 1);
  EXPECT_NEAR(integ.state()[0], 0.5, 1e-5);  // x = 1 / (1 + t)
  integ.reinit(0.0, Eigen::VectorXd::Constant(1, 2.0));
  integ.advance_to(0.5);
  EXPECT_EQ(integ.stats().jac_evals, 2);
  EXPECT_DOUBLE_EQ(integ.linear_part()(0, 0), -4.0);
  EXPECT_NEAR(integ.state()[0], 1.0, 1e-5);  // x = 2 / (1 + 2 t)
}

// An oscillator whose frequency w (a state) decays, as the rotor modes move with the rotor
// speed: x0'' + 2 zeta w x0' + w^2 x0 = 0, w' = -k w, with w / w(0) its scheduling quantity.
class DriftingOscillator final : public OdeSystem {
 public:
  int size() const override { return 3; }
  void rhs(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) override {
    d[0] = x[1];
    d[1] = -x[2] * x[2] * x[0] - 2.0 * kZeta * x[2] * x[1];
    d[2] = -kDecay * x[2];
  }
  bool has_jacobian() const override { return true; }
  void jacobian(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> J) override {
    J(0, 1) = 1.0;
    J(1, 0) = -x[2] * x[2];
    J(1, 1) = -2.0 * kZeta * x[2];
    J(1, 2) = -2.0 * x[2] * x[0] - 2.0 * kZeta * x[1];
    J(2, 2) = -kDecay;
  }
  int n_scheduling() const override { return scheduled_ ? 1 : 0; }
  void scheduling_rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d,
                      Eigen::Ref<Eigen::VectorXd> s) override {
    rhs(t, x, d);
    s[0] = x[2] / kW0;
  }
  explicit DriftingOscillator(bool scheduled) : scheduled_(scheduled) {}
  static constexpr double kW0 = 320.0, kZeta = 0.05, kDecay = 0.3;

 private:
  bool scheduled_;
};

// With a threshold, L is taken again each time the scheduling quantity has moved by more
// than it (here every 5 % of a frequency falling from 320 rad/s to 74 % in 1 s): the mode
// stays in the exact linear part, where the frozen L leaves it in the explicit remainder.
TEST(ExponentialRk4Integrator, RelinearizesWhereTheSchedulingQuantityMoves) {
  const Eigen::Vector3d x0(0.01, 0.0, DriftingOscillator::kW0);
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const Eigen::VectorXd ref =
      make_integrator(std::make_shared<DriftingOscillator>(false), 0.0, x0, tight)->advance_to(1.0);
  auto run = [&](bool scheduled, double threshold, long* jac_evals) {
    IntegratorOptions o = etd(0.01);  // h w = 3.2, as the fast preset's 3.5 / Omega
    o.relinearization_threshold = threshold;
    ExponentialRk4Integrator integ(std::make_shared<DriftingOscillator>(scheduled), 0.0, x0, o);
    for (int k = 1; k <= 50; ++k) integ.advance_to(0.02 * k);
    *jac_evals = integ.stats().jac_evals;
    if (threshold > 0.0 && scheduled) {
      EXPECT_LE(std::abs(integ.linearization_scheduling()[0] * DriftingOscillator::kW0 - integ.state()[2]),
                (threshold + 0.01) * DriftingOscillator::kW0);  // at most one step past it
    }
    return std::abs(integ.state()[0] - ref[0]) / x0[0];
  };
  long frozen_jacs = 0, rule_jacs = 0, unscheduled_jacs = 0;
  const double frozen = run(true, 0.0, &frozen_jacs);
  const double rule = run(true, 0.05, &rule_jacs);
  const double unscheduled = run(false, 0.05, &unscheduled_jacs);
  EXPECT_EQ(frozen_jacs, 1);
  EXPECT_EQ(unscheduled_jacs, 1);  // no scheduling quantities: the threshold has nothing to test
  EXPECT_EQ(unscheduled, frozen);
  // w falls by exp(-0.3) = 0.741: moves of a little over 5 % of w0 take L again 4 or 5 times
  // after the first (the last step starts at w / w0 = 0.743).
  EXPECT_GE(rule_jacs, 5);
  EXPECT_LE(rule_jacs, 6);
  EXPECT_LT(rule, 0.2 * frozen) << rule << " " << frozen;  // measured: 2e-8 against 1.6e-4
  IntegratorOptions bad = etd(0.01);
  bad.relinearization_threshold = -0.1;
  try {
    ExponentialRk4Integrator integ(std::make_shared<DriftingOscillator>(true), 0.0, x0, bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("relinearization_threshold"), std::string::npos) << e.what();
  }
}

// Every output interval is divided into the fewest equal steps of at most max_step; no
// right-hand side is evaluated beyond the output time.
TEST(ExponentialRk4Integrator, EqualStepsToEachOutputTime) {
  double t_max = 0.0;
  auto sys = std::make_shared<FunctionOdeSystem>(
      1, [&](double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        t_max = std::max(t_max, t);
        d[0] = -x[0];
      });
  ExponentialRk4Integrator integ(sys, 0.0, Eigen::VectorXd::Constant(1, 1.0), etd(0.004));
  integ.advance_to(0.02);
  EXPECT_EQ(integ.stats().steps, 5);
  EXPECT_LE(t_max, 0.02);
  integ.advance_to(0.03);
  EXPECT_EQ(integ.stats().steps, 8);  // 0.01 / 0.004 -> 3 equal steps
  EXPECT_LE(t_max, 0.03);
  EXPECT_NEAR(integ.state()[0], std::exp(-0.03), 1e-13);  // linear: exact
  const Solution s = integ.solve_steps(0.05);
  EXPECT_EQ(s.t.size(), 6);  // the start and 5 steps of 0.004
}

TEST(ExponentialRk4Integrator, FailuresAndOptionChecks) {
  // A right-hand side that is non-finite beyond x = 2 fails recoverably, retried with
  // more steps, then the interval fails with the solver's own message.
  auto blowup = std::make_shared<FunctionOdeSystem>(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> d) {
        d[0] = x[0] > 2.0 ? std::nan("") : 1.0 + x[0] * x[0];
      });
  ExponentialRk4Integrator integ(blowup, 0.0, Eigen::VectorXd::Constant(1, 1.0), etd(0.1));
  try {
    integ.advance_to(1.0);
    FAIL();
  } catch (const SolverError& e) {
    EXPECT_EQ(std::string(e.flag_name()), "ETDRK4_REPTD_RHSFUNC_ERR") << e.what();
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(integ.time(), 0.0);  // left at the interval's start
  // A fatal right-hand side.
  auto fatal = std::make_shared<FunctionOdeSystem>(
      1, [](double t, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> d) {
        if (t > 0.05) throw std::runtime_error("model exploded");
        d[0] = 0.0;
      });
  ExponentialRk4Integrator f2(fatal, 0.0, Eigen::VectorXd::Zero(1), etd(0.02));
  try {
    f2.advance_to(0.1);
    FAIL();
  } catch (const SolverError& e) {
    EXPECT_EQ(std::string(e.flag_name()), "ETDRK4_RHSFUNC_FAIL");
    EXPECT_NE(std::string(e.what()).find("model exploded"), std::string::npos) << e.what();
  }
  // A non-finite Jacobian names the entry.
  auto badjac = std::make_shared<FunctionOdeSystem>(
      1, [](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> d) { d[0] = 0.0; },
      [](double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> J) { J(0, 0) = INFINITY; });
  ExponentialRk4Integrator f3(badjac, 0.0, Eigen::VectorXd::Zero(1), etd(0.02));
  try {
    f3.advance_to(0.1);
    FAIL();
  } catch (const SolverError& e) {
    EXPECT_EQ(std::string(e.flag_name()), "ETDRK4_LSETUP_FAIL");
    EXPECT_NE(std::string(e.what()).find("df/dx(0, 0) = inf"), std::string::npos) << e.what();
  }
  // Too many steps.
  IntegratorOptions few = etd(0.001);
  few.max_steps = 10;
  ExponentialRk4Integrator f4(fatal, 0.0, Eigen::VectorXd::Zero(1), few);
  EXPECT_THROW(f4.advance_to(0.05), SolverError);
  // Options: the step bound is required; the method must be etdrk4.
  IntegratorOptions none = etd(0.0);
  try {
    make_integrator(fatal, 0.0, Eigen::VectorXd::Zero(1), none);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("etdrk4"), std::string::npos) << e.what();
  }
  IntegratorOptions rk = etd(0.01);
  rk.method = Method::Rk4;
  EXPECT_THROW(ExponentialRk4Integrator(fatal, 0.0, Eigen::VectorXd::Zero(1), rk), std::invalid_argument);
  EXPECT_EQ(method_from_string("etdrk4"), Method::Etdrk4);
  EXPECT_EQ(to_string(Method::Etdrk4), "etdrk4");
}
