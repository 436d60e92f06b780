// The assembled helicopter model: finite derivatives, exact Jacobian against central
// differences for every model option (with and without shaft tilt), the shaft tilt as a
// rotation of the rotor's frame, momentum theory in hover, integration by CVODE.
#include <gtest/gtest.h>

#include <simmodheli/model/helicopter.hpp>
#include <simmodheli/numerics/make_integrator.hpp>

#include "support/jacobian_check.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace simmodheli;

namespace {
Eigen::VectorXd test_state(const Helicopter& h) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
  x.head(12) << 3.0, 0.4, -0.3, 0.1, -0.05, 0.08, 0.03, -0.04, 0.5, 1.0, -2.0, -10.0;
  for (int i = 12; i < h.n_states(); ++i) x[i] = 0.01 * ((i % 3) - 1) + 0.005;
  return x;
}
const Eigen::Vector4d kInput(0.09, 0.01, -0.015, 0.05);
// Shaft tilted 3 deg forward and 2 deg to port, tail rotor canted 6 deg.
HelicopterParameters tilted_parameters() {
  HelicopterParameters p = xcell60_parameters();
  p.mr_shaft_tilt_lon = 0.052;
  p.mr_shaft_tilt_lat = -0.035;
  p.tr_cant = 0.105;
  return p;
}
}  // namespace

class HelicopterOptions : public ::testing::TestWithParam<std::tuple<FlappingModel, FlybarModel, bool>> {};

TEST_P(HelicopterOptions, JacobianMatchesCentralDifferences) {
  ModelOptions opt{std::get<0>(GetParam()), std::get<1>(GetParam())};
  Helicopter h(std::get<2>(GetParam()) ? tilted_parameters() : xcell60_parameters(), opt);
  const Eigen::VectorXd x = test_state(h);
  Eigen::VectorXd f(h.n_states());
  h.derivatives(x, kInput, f);
  ASSERT_TRUE(f.allFinite());
  simmodheli::testing::expect_jacobian_matches_central_differences(h, x, kInput, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(AllOptions, HelicopterOptions,
                         ::testing::Combine(::testing::Values(FlappingModel::Dynamic, FlappingModel::QuasiSteady),
                                            ::testing::Values(FlybarModel::SecondOrder, FlybarModel::FirstOrder,
                                                              FlybarModel::None),
                                            ::testing::Bool()));

TEST(Helicopter, ShaftTiltRotatesTheMainRotorFrame) {
  // A tilted shaft is the untilted rotor seen from rotated axes: with the hub at r and the
  // body velocity and rates (v, w), the tilted rotor's loads are R F0 and R M0, where F0, M0
  // are the loads of an untilted rotor with its hub at R^T r, moving with R^T v, R^T w
  // (same flapping and bar states, same inputs). Either sense of rotation, every option.
  for (int sense : {1, -1}) {
    for (FlybarModel bar : {FlybarModel::SecondOrder, FlybarModel::None}) {
      HelicopterParameters pt = tilted_parameters();
      pt.mr_rotation = sense;
      pt.mr_hub_x = 0.02;
      const Eigen::Matrix3d R = hub_to_body(pt.mr_shaft_tilt_lon, pt.mr_shaft_tilt_lat);
      HelicopterParameters p0 = pt;
      p0.mr_shaft_tilt_lon = p0.mr_shaft_tilt_lat = 0.0;
      const Eigen::Vector3d r0 = R.transpose() * Eigen::Vector3d(pt.mr_hub_x, pt.mr_hub_y, pt.mr_hub_z);
      p0.mr_hub_x = r0.x();
      p0.mr_hub_y = r0.y();
      p0.mr_hub_z = r0.z();
      const ModelOptions opt{FlappingModel::Dynamic, bar};
      const Helicopter ht(pt, opt), h0(p0, opt);
      Eigen::VectorXd x = test_state(ht), x0 = x;
      x0.segment<3>(0) = R.transpose() * x.segment<3>(0);
      x0.segment<3>(3) = R.transpose() * x.segment<3>(3);
      x0[8] = x[8];  // heading, position: only the density (altitude) matters to the rotor
      const ComponentLoads<double> lt = ht.component_loads(x, kInput), l0 = h0.component_loads(x0, kInput);
      EXPECT_LT((lt.main_rotor.force - R * l0.main_rotor.force).norm(), 1e-12 * l0.main_rotor.force.norm());
      EXPECT_LT((lt.main_rotor.moment - R * l0.main_rotor.moment).norm(), 1e-12 * l0.main_rotor.moment.norm());
      EXPECT_NEAR(lt.mr_thrust_coefficient, l0.mr_thrust_coefficient, 1e-15);
      // The downwash acts along the shaft: the fuselage's vertical drag area sees it along R e_z.
      EXPECT_LT((shaft_axis(pt.mr_shaft_tilt_lon, pt.mr_shaft_tilt_lat) - R.col(2)).norm(), 1e-15);
    }
  }
  // The axes: forward tilt puts the thrust (up the shaft, -z_hub) forward, lateral tilt to starboard.
  const Eigen::Matrix3d R = hub_to_body(0.1, 0.2);
  EXPECT_GT(-R.col(2).x(), 0.0);
  EXPECT_GT(-R.col(2).y(), 0.0);
  EXPECT_NEAR(R.col(0).y(), 0.0, 1e-15);  // the azimuth reference stays in the plane of symmetry
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(Helicopter, TailRotorCantTiltsTheThrustUp) {
  for (int sense : {1, -1}) {
    HelicopterParameters p = xcell60_parameters();
    p.mr_rotation = sense;
    p.tr_cant = 0.2;
    const Helicopter h(p);
    const Eigen::Vector3d e = h.tail_rotor().thrust_axis();
    EXPECT_NEAR(e.z(), -std::sin(0.2), 1e-15);
    EXPECT_NEAR(e.y(), sense * std::cos(0.2), 1e-15);
    const ComponentLoads<double> l = h.component_loads(test_state(h), kInput);
    EXPECT_LT((l.tail_rotor.force - e * l.tr_thrust).norm(), 1e-12 * std::abs(l.tr_thrust));
  }
}

// atan2_ad (the lifting surfaces' incidence) takes atan(y / x) for x > 0: the angle of
// std::atan2 within two ulps over the right half-plane (x = +0: +-pi/2), std::atan2's own
// elsewhere, and the AD derivative (x dy - y dx) / (x^2 + y^2).
TEST(Helicopter, Atan2AdIsAtan2) {
  double worst = 0.0;
  for (double x : {0.0, 1e-300, 1e-12, 0.003, 0.5, 1.0, 7.0, 1e5, 1e300})
    for (double y : {-1e300, -3e4, -2.0, -1.0, -0.1, -1e-9, 0.0, 1e-20, 0.25, 1.0, 9.5, 1e8}) {
      if (x == 0.0 && y == 0.0) continue;
      const double want = std::atan2(y, x), got = atan2_ad(y, x);
      worst = std::max(worst, std::abs(got - want) / std::max(std::abs(want), std::numeric_limits<double>::min()));
      EXPECT_EQ(atan2_ad(y, -x), std::atan2(y, -x)) << y << ", " << -x;  // the left half-plane: atan2 itself
    }
  EXPECT_LE(worst, 2.0 * std::numeric_limits<double>::epsilon());
  EXPECT_EQ(atan2_ad(-2.0, 0.0), -M_PI / 2);
  using A = AutoDiff<2>;
  const Eigen::Matrix<A, 2, 1> z = seed_autodiff<2>(Eigen::Vector2d(0.3, 2.5));  // y, x
  const A a = atan2_ad(z[0], z[1]);
  EXPECT_NEAR(a.value(), std::atan2(0.3, 2.5), 1e-16);
  EXPECT_NEAR(a.derivatives()[0], 2.5 / (0.3 * 0.3 + 2.5 * 2.5), 1e-16);
  EXPECT_NEAR(a.derivatives()[1], -0.3 / (0.3 * 0.3 + 2.5 * 2.5), 1e-16);
}

// The generated flap forcing (the main rotor's, every evaluation) is the flap matrices'
// (gamma/8) [B_theta theta + B_omega (pbar, qbar) + B_lambda lambda], in hover and forward flight.
TEST(Helicopter, FlapForcingIsTheMatricesProduct) {
  double worst = 0.0;
  for (double mux : {0.0, 0.08, -0.3})
    for (double muy : {0.0, 0.05, -0.2}) {
      const double gamma = 3.7, lb2 = 1.2;
      const Eigen::Vector4d th(0.11, -0.02, 0.015, -0.08), la(-0.01, 0.05, 0.012, -0.007);
      const Eigen::Vector2d om(0.003, -0.004);
      const closed_form::FlapMatrices<double> fm = closed_form::flap_matrices_hub<double>(mux, muy, gamma, lb2);
      const Eigen::Vector3d want = gamma / 8.0 * (fm.B_theta * th + fm.B_omega * om + fm.B_lambda * la);
      const Eigen::Vector3d got = closed_form::flap_forcing_hub<double>(mux, muy, gamma, th[0], th[1], th[2], th[3],
                                                                        om[0], om[1], la[0], la[1], la[2], la[3]);
      worst = std::max(worst, (got - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff());
    }
  EXPECT_LE(worst, 1e-14);
}

TEST(Helicopter, StateNamesAndSizes) {
  Helicopter full(xcell60_parameters());
  EXPECT_EQ(full.n_states(), 22);
  EXPECT_EQ(full.state_names()[12], "beta0");
  EXPECT_EQ(full.state_names()[21], "beta1s_flybar_dot");
  Helicopter small(xcell60_parameters(), {FlappingModel::QuasiSteady, FlybarModel::None});
  EXPECT_EQ(small.n_states(), 12);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(13), out(22);
  EXPECT_THROW(full.derivatives(bad, kInput, out), std::invalid_argument);
}

TEST(Helicopter, HoverInducedVelocityIsMomentumTheory) {
  Helicopter h(xcell60_parameters(), {FlappingModel::QuasiSteady, FlybarModel::None});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  const ComponentLoads<double> c = h.component_loads(x, kInput);
  const double R = h.parameters().mr_radius, A = M_PI * R * R, rho = c.density;
  const double T = c.mr_thrust_coefficient * rho * A * std::pow(h.main_rotor().tip_speed(), 2);
  EXPECT_NEAR(c.mr_lambda0 * h.main_rotor().tip_speed(), std::sqrt(T / (2 * rho * A)), 1e-10);
}

TEST(Helicopter, IntegratesWithCvode) {
  auto h = std::make_shared<const Helicopter>(xcell60_parameters());
  auto ode = std::make_shared<HelicopterOde>(h, kInput);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(h->n_states());
  x[rb::Z] = -50.0;
  CvodeIntegrator integ(ode, 0.0, x, IntegratorOptions{1e-6, 1e-8});
  const Eigen::VectorXd& x1 = integ.advance_to(0.5);
  EXPECT_TRUE(x1.allFinite());
  EXPECT_GT(integ.stats().jac_evals, 0);
}

// Issue 13: the checked entry points name a state beyond its physical bound (rotor angles,
// body speeds and rates, flapping and bar rates, rotor speed) or not finite, and a
// non-finite output by its row and column.
TEST(HelicopterChecks, StateBeyondItsBoundIsRefusedByName) {
  const HelicopterParameters p = xcell60_parameters();
  Helicopter h(p, ModelOptions{FlappingModel::Dynamic, FlybarModel::SecondOrder, RotorSpeedModel::Governed});
  const Eigen::VectorXd x = test_state(h);
  Eigen::VectorXd f(h.n_states()), u(h.n_inputs());
  u = kInput;
  ASSERT_EQ(h.state_bound_violation(x), -1);
  const double om = p.mr_omega, rate = kMaxRotorRateRatio * om * kMaxRotorAngle;
  const int omega = h.rotor_speed_offset();
  // index, a value just inside, one just outside, the message's unit and bound
  struct Case {
    int i;
    double inside, outside;
    std::string text;
  };
  std::ostringstream body_rate, rotor_rate, rotor_speed;
  body_rate << "rad/s is beyond the bound |rate| <= " << kMaxBodyRateRatio * om << " rad/s of the body rates";
  rotor_rate << "rad/s is beyond the bound |rate| <= " << rate << " rad/s of the flapping and bar rates";
  const double ne = p.engine_gear_ratio * om;  // the engine at the rotor's speed
  std::ostringstream engine_speed;
  engine_speed << "rad/s is beyond the bound |engine_speed| <= " << kMaxRotorSpeedRatio * ne;
  rotor_speed << "rad/s is outside the bound 0 < omega <= " << kMaxRotorSpeedRatio * om << " rad/s of the rotor speed";
  const std::vector<Case> cases = {
      {0, 339.0, 341.0, "m/s is beyond the bound |speed| <= 340 m/s"},
      {2, -339.0, -341.0, "m/s is beyond the bound |speed| <= 340 m/s"},
      {4, -0.99 * om, -1.01 * om, body_rate.str()},
      {5, 0.99 * om, 1.01 * om, body_rate.str()},
      {13, 0.99, 1.01, "rad is beyond the bound |angle| <= 1 rad"},
      {17, -0.99 * rate, -1.01 * rate, rotor_rate.str()},
      {19, -0.99, -1.01, "rad is beyond the bound |angle| <= 1 rad"},
      {20, 0.99 * rate, 1e300, rotor_rate.str()},
      {omega, 2.99 * om, 3.01 * om, rotor_speed.str()},
      {omega, 1e-3, 0.0, rotor_speed.str()},
      {omega, 1e-3, -om, rotor_speed.str()},
      {7, 0.3, std::nan(""), "is not finite"},
      {omega + 1, 2.99 * ne, 3.01 * ne, engine_speed.str()},
      {omega + 2, 1e6, std::numeric_limits<double>::infinity(), "is not finite"},
  };
  for (const Case& c : cases) {
    Eigen::VectorXd y = x;
    y[c.i] = c.inside;
    EXPECT_EQ(h.state_bound_violation(y), -1) << h.state_names()[c.i] << " = " << c.inside;
    y[c.i] = c.outside;
    EXPECT_EQ(h.state_bound_violation(y), c.i) << h.state_names()[c.i] << " = " << c.outside;
    std::ostringstream head;
    head << "Helicopter: state " << h.state_names()[c.i] << " = " << c.outside << " " << c.text;
    try {
      h.derivatives(y, u, f);
      ADD_FAILURE() << "accepted " << h.state_names()[c.i] << " = " << c.outside;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(head.str(), 0), 0u) << e.what() << "\nexpected: " << head.str();
    }
    // with the argument's name: its index too
    std::ostringstream named;
    named << "simulate: x0[" << c.i << "] (" << h.state_names()[c.i] << ") = " << c.outside;
    try {
      h.check_state(y, "simulate", "x0");
      ADD_FAILURE();
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(named.str(), 0), 0u) << e.what();
    }
  }
  // position, attitude and the governor's integral: only finite (theta's singularity and
  // the altitude are the model's own checks)
  Eigen::VectorXd y = x;
  y[rb::X] = 1e12;
  y[rb::PSI] = -1e6;
  y[omega + 2] = 1e30;  // omega, engine_speed, governor_integral
  EXPECT_EQ(h.state_bound_violation(y), -1);
  EXPECT_DOUBLE_EQ(h.state_upper_bound(20), rate);
  EXPECT_DOUBLE_EQ(h.state_lower_bound(3), -kMaxBodyRateRatio * om);
}

TEST(HelicopterChecks, NonFiniteOutputNamedByRowAndColumn) {
  const std::vector<std::string> rows{"u", "w"}, cols{"u", "theta0"};
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_NO_THROW(check_finite_output("A", rows, cols, m));
  m(1, 1) = std::numeric_limits<double>::infinity();
  m(1, 0) = std::nan("");
  try {
    check_finite_output("Helicopter: Jacobian A", rows, cols, m);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("Helicopter: Jacobian A[w, u] = nan is not finite", 0), 0u) << e.what();
  }
  Eigen::VectorXd v = Eigen::VectorXd::Zero(2);
  v[1] = -std::numeric_limits<double>::infinity();
  try {
    check_finite_output("Helicopter: derivative", rows, {}, v);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("Helicopter: derivative d(w)/dt = -inf is not finite", 0), 0u) << e.what();
  }
}
