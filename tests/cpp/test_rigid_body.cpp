// The rigid body of eq. (1): conservation laws, free fall, Euler kinematics, the exact
// (automatic-differentiation) Jacobian and parameter validation.
#include <gtest/gtest.h>

#include <simmodheli/numerics/make_integrator.hpp>
#include <simmodheli/components/rigid_body.hpp>

#include "support/jacobian_check.hpp"

#include <cmath>
#include <limits>
#include <memory>

using namespace simmodheli;

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

RigidBody asymmetric_body(double gravity) { return RigidBody::from_moments(8.2, 0.18, 0.34, 0.28, 0.03, gravity); }

}  // namespace

TEST(RigidBody, TorqueFreeAsymmetricBodyConservesEnergyAndMomentum) {
  const RigidBody body = asymmetric_body(0.0);
  auto ode = std::make_shared<RigidBodyOde>(body, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(rb::kSize);
  x0.segment<3>(rb::U) << 1.0, -0.5, 0.2;
  // Spin mostly about the major axis (y) with sizeable x and z rates, so the body
  // nutates and precesses; rolled so that body y points roughly down, which keeps the
  // motion away from the Euler singularity at theta = 90 deg.
  x0.segment<3>(rb::P) << 0.6, 2.0, -0.8;
  x0.segment<3>(rb::PHI) << 1.4, -0.2, 0.3;
  IntegratorOptions opts;
  opts.rtol = 1e-12;
  opts.atol = 1e-14;
  CvodeIntegrator integ(ode, 0.0, x0, opts);
  const double E0 = body.kinetic_energy(x0);
  const Eigen::Vector3d H0 = body.angular_momentum_earth(x0);
  double max_dE = 0.0, max_dH = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const Eigen::VectorXd& x = integ.advance_to(0.1 * k);
    max_dE = std::max(max_dE, std::abs(body.kinetic_energy(x) - E0) / E0);
    max_dH = std::max(max_dH, (body.angular_momentum_earth(x) - H0).norm() / H0.norm());
  }
  EXPECT_DOUBLE_EQ(integ.time(), 100.0);
  EXPECT_LT(max_dE, 1e-8);
  EXPECT_LT(max_dH, 1e-8);
}

TEST(RigidBody, FreeFallMatchesClosedForm) {
  const RigidBody body = asymmetric_body(kStandardGravity);
  auto ode = std::make_shared<RigidBodyOde>(body, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(rb::kSize);
  const double phi = 0.3, theta = -0.2, psi = 1.1;
  x0[rb::PHI] = phi;
  x0[rb::THETA] = theta;
  x0[rb::PSI] = psi;
  x0.segment<3>(rb::X) << 10.0, -5.0, -100.0;
  IntegratorOptions opts;
  opts.rtol = 1e-11;
  opts.atol = 1e-12;
  CvodeIntegrator integ(ode, 0.0, x0, opts);
  const Eigen::Matrix3d Rm = rotation_body_to_earth<double>(phi, theta, psi);
  for (double t : {0.5, 1.0, 2.0, 3.0}) {
    const Eigen::VectorXd& x = integ.advance_to(t);
    const Eigen::Vector3d v_body = Rm.transpose() * Eigen::Vector3d(0, 0, kStandardGravity * t);
    EXPECT_NEAR((x.segment<3>(rb::U) - v_body).norm(), 0.0, 1e-8);
    EXPECT_NEAR(x[rb::X], 10.0, 1e-8);
    EXPECT_NEAR(x[rb::Y], -5.0, 1e-8);
    EXPECT_NEAR(x[rb::Z], -100.0 + 0.5 * kStandardGravity * t * t, 1e-8);
    EXPECT_NEAR(x.segment<3>(rb::P).norm(), 0.0, 1e-14);
    EXPECT_NEAR(x[rb::PHI], phi, 1e-14);
  }
}

TEST(RigidBody, EulerKinematicsAgreeWithRotationMatrixIntegration) {
  const RigidBody body = asymmetric_body(0.0);
  auto ode = std::make_shared<RigidBodyOde>(body, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, -0.01, 0.015));
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(rb::kSize);
  x0.segment<3>(rb::P) << 0.4, 0.2, -0.6;
  x0.segment<3>(rb::PHI) << 0.2, 0.1, -0.5;
  // Reference: omega dynamics plus R' = R [omega]x, with R stored column-major.
  const Eigen::Matrix3d I = body.inertia(), Iinv = body.inertia_inverse();
  const Eigen::Vector3d n(0.02, -0.01, 0.015);
  auto ref = std::make_shared<FunctionOdeSystem>(
      12, [&](double, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> d) {
        const Eigen::Vector3d w = y.head<3>();
        Eigen::Map<const Eigen::Matrix3d> Rm(y.data() + 3);
        d.head<3>() = Iinv * (n - w.cross(I * w));
        Eigen::Map<Eigen::Matrix3d>(d.data() + 3) = Rm * skew(w);
      });
  Eigen::VectorXd y0(12);
  y0.head<3>() = x0.segment<3>(rb::P);
  Eigen::Map<Eigen::Matrix3d>(y0.data() + 3) = rotation_body_to_earth<double>(0.2, 0.1, -0.5);
  IntegratorOptions opts;
  opts.rtol = 1e-11;
  opts.atol = 1e-13;
  CvodeIntegrator a(ode, 0.0, x0, opts), b(ref, 0.0, y0, opts);
  for (int k = 1; k <= 20; ++k) {
    const double t = 0.5 * k;
    const Eigen::VectorXd xa = a.advance_to(t);
    const Eigen::VectorXd yb = b.advance_to(t);
    const Eigen::Matrix3d Ra = rotation_body_to_earth<double>(xa[rb::PHI], xa[rb::THETA], xa[rb::PSI]);
    Eigen::Map<const Eigen::Matrix3d> Rb(yb.data() + 3);
    EXPECT_LT((Ra - Rb).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((xa.segment<3>(rb::P) - yb.head<3>()).norm(), 1e-8);
  }
}

TEST(RigidBody, AutodiffJacobianMatchesCentralDifferences) {
  const RigidBody body = asymmetric_body(kStandardGravity);
  RigidBodyOde ode(body, Eigen::Vector3d(1.0, -2.0, -70.0), Eigen::Vector3d(0.1, 0.2, -0.3));
  Eigen::VectorXd x(rb::kSize);
  x << 3.0, -0.5, 0.4, 0.2, -0.3, 0.5, 0.1, -0.2, 2.0, 1.0, 2.0, -3.0;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rb::kSize, rb::kSize);
  ode.jacobian(0.0, x, J);
  const Eigen::MatrixXd Jfd = simmodheli::testing::central_differences(
      [&](const Eigen::VectorXd& z, Eigen::VectorXd& f) { ode.rhs(0.0, z, f); }, x, rb::kSize,
      Eigen::VectorXd::Constant(rb::kSize, 1e-6));
  EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-7);
}

// EulerTrig::euler_rates (the rigid body's Q(lambda) w without forming Q) equals the matrix
// product, in value and in its exact AD derivatives, over attitudes up to the singularity.
TEST(RigidBody, EulerRatesEqualTheRateMatrixTimesTheRates) {
  using A = AutoDiff<6>;
  double worst = 0.0, worst_d = 0.0;
  for (double phi : {-3.0, -0.7, 0.0, 0.05, 1.2, 3.1})
    for (double theta : {-1.5, -0.4, 0.0, 0.3, 1.5}) {
      Eigen::Matrix<double, 6, 1> z;
      z << phi, theta, 0.4, -0.3, 0.8, -1.1;  // phi, theta, w
      const Eigen::Matrix<A, 6, 1> za = seed_autodiff<6>(z);
      const EulerTrig<A> trig(za[0], za[1]);
      const Vector3<A> w(za[2], za[3], za[4] * za[5]);
      const Vector3<A> direct = trig.euler_rates(w), product = trig.euler_rate_matrix() * w;
      for (int i = 0; i < 3; ++i) {
        const double scale = std::max(1.0, std::abs(product[i].value()));
        worst = std::max(worst, std::abs(direct[i].value() - product[i].value()) / scale);
        const double dscale = std::max(1.0, product[i].derivatives().cwiseAbs().maxCoeff());
        worst_d =
            std::max(worst_d, (direct[i].derivatives() - product[i].derivatives()).cwiseAbs().maxCoeff() / dscale);
      }
    }
  EXPECT_LE(worst, 4.0 * std::numeric_limits<double>::epsilon());
  EXPECT_LE(worst_d, 4.0 * std::numeric_limits<double>::epsilon());
  const EulerTrig<double> near(0.1, M_PI / 2 - 1e-4);
  EXPECT_THROW(near.euler_rates(Eigen::Vector3d(0.1, 0.2, 0.3)), std::invalid_argument);
}

TEST(RigidBody, EulerSingularityIsAClearError) {
  const RigidBody body = asymmetric_body(kStandardGravity);
  Eigen::Matrix<double, 12, 1> x = Eigen::Matrix<double, 12, 1>::Zero(), d;
  x[rb::THETA] = M_PI / 2 - 1e-4;
  try {
    body.derivatives<double>(x, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), d);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("theta"), std::string::npos) << e.what();
  }
  x[rb::THETA] = 1.5;  // 85.9 deg: still fine
  EXPECT_NO_THROW(body.derivatives<double>(x, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), d));
}

TEST(RigidBody, BadMassPropertiesAreRefusedWithTheirValues) {
  auto expect_message = [](auto make, const std::string& needle) {
    try {
      make();
      FAIL() << "expected std::invalid_argument containing " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_message([] { RigidBody::from_moments(-1.0, 1, 1, 1); }, "mass = -1");
  expect_message([] { RigidBody::from_moments(std::nan(""), 1, 1, 1); }, "mass = nan");
  expect_message([] { RigidBody::from_moments(1.0, 1, 1, 1, 2.0); }, "positive definite");
  expect_message([] { RigidBody::from_moments(1.0, 0.1, 0.1, 1.0); }, "triangle inequality");
  Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  I(0, 1) = 0.1;
  expect_message([&] { RigidBody(1.0, I); }, "symmetric");
}
