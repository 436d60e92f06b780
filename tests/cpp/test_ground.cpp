// The ground option: skid landing gear (spring-damper contact points with regularised
// Coulomb friction) on flat terrain, and Cheeseman & Bennett's ground effect on the main
// rotor's inflow: loads, the exact Jacobian against central differences in contact, no
// effect above the ground, and the option off leaving the paper's model as it was.
#include <gtest/gtest.h>

#include <simmodheli/components/landing_gear.hpp>
#include <simmodheli/model/helicopter.hpp>

#include "support/jacobian_check.hpp"

#include <cmath>

using namespace simmodheli;

namespace {

ModelOptions with_ground(RotorSpeedModel rs = RotorSpeedModel::Constant) {
  ModelOptions o;
  o.ground = true;
  o.rotor_speed = rs;
  return o;
}

// Standing on the skids, each pressed 8 mm in (a little roll and pitch: the points differ),
// sliding forward and sideways and rotating: every contact term is active.
Eigen::VectorXd on_ground(const Helicopter& h) {
  const HelicopterParameters& p = h.parameters();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(h.n_states());
  x.head(12) << 0.3, -0.2, 0.05, 0.02, -0.03, 0.1, 0.01, -0.008, 0.4, 0.0, 0.0,
      -p.ground_altitude - p.gear_z + 0.008;
  for (int i = 12; i < h.n_states(); ++i) x[i] = 0.01 * ((i % 3) - 1) + 0.005;
  if (h.variable_rotor_speed()) x[h.rotor_speed_offset()] = 0.97 * p.mr_omega;
  return x;
}

Eigen::VectorXd input(const Helicopter& h) {
  Eigen::VectorXd u(h.n_inputs());
  u.head(4) << 0.03, 0.01, -0.015, 0.05;
  if (h.n_inputs() > 4) u[4] = 0.6;
  return u;
}

}  // namespace

TEST(LandingGear, StaticContactAndFriction) {
  HelicopterParameters p;
  const LandingGear gear(p);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double d = 0.005;  // level, every point 5 mm in, at rest
  const Eigen::Vector3d pos(0.0, 0.0, -p.gear_z + d), zero = Eigen::Vector3d::Zero();
  double pen = 0.0;
  const Loads<double> rest = gear.evaluate<double>(I, pos, zero, zero, 0.0, &pen);
  EXPECT_NEAR(pen, d, 1e-15);
  EXPECT_NEAR(rest.force.z(), -4.0 * p.gear_stiffness * d, 1e-9);
  EXPECT_NEAR(rest.force.x(), 0.0, 1e-12);
  EXPECT_NEAR(rest.moment.norm(), 0.0, 1e-9);  // symmetric points
  // Sliding forward at 1 m/s (>> gear_slip_velocity): the friction is mu N backwards.
  const Loads<double> slide = gear.evaluate<double>(I, pos, Eigen::Vector3d(1.0, 0.0, 0.0), zero, 0.0);
  const double N = 4.0 * p.gear_stiffness * d;
  EXPECT_NEAR(slide.force.x(), -p.gear_friction * N / std::sqrt(1.0 + std::pow(p.gear_slip_velocity, 2)), 1e-9);
  // A pitching moment: friction below the c.g. pitches the nose down (negative M for forward slip
  // with the points below: r x F with r_z > 0 and F_x < 0 gives M_y = r_z F_x < 0).
  EXPECT_LT(slide.moment.y(), 0.0);
  // Lifted 1 mm: nothing at all, and the height of the lowest point is reported.
  const Loads<double> air = gear.evaluate<double>(I, Eigen::Vector3d(0.0, 0.0, -p.gear_z - 0.001), zero, zero, 0.0, &pen);
  EXPECT_EQ(air.force.norm(), 0.0);
  EXPECT_NEAR(pen, -0.001, 1e-15);
  // Moving up out of the ground fast: the damper cannot pull (N >= 0).
  const Loads<double> leaving = gear.evaluate<double>(I, pos, Eigen::Vector3d(0.0, 0.0, -5.0), zero, 0.0);
  EXPECT_LE(leaving.force.z(), 0.0);
  EXPECT_GT(leaving.force.z(), -1e-6 * N);
}

TEST(Ground, JacobianMatchesCentralDifferencesInContact) {
  for (RotorSpeedModel rs : {RotorSpeedModel::Constant, RotorSpeedModel::Governed}) {
    Helicopter h(HelicopterParameters{}, with_ground(rs));
    const Eigen::VectorXd x = on_ground(h), u = input(h);
    const ComponentLoads<double> c = h.component_loads(x, u);
    ASSERT_GT(c.gear_penetration, 0.005);
    ASSERT_GT(-c.landing_gear.force.z(), 10.0);
    ASSERT_GT(c.ground_effect, 0.1);
    simmodheli::testing::expect_jacobian_matches_central_differences(h, x, u, 2e-5);
  }
}

TEST(Ground, HighAboveTheGroundOnlyTheFadedGroundEffectRemains) {
  const HelicopterParameters p;
  const Helicopter plain(p), ground(p, with_ground());
  Eigen::VectorXd x = on_ground(plain);
  x[rb::Z] = -500.0;
  const Eigen::VectorXd u = input(plain);
  Eigen::VectorXd f0(plain.n_states()), f1(plain.n_states());
  plain.derivatives(x, u, f0);
  ground.derivatives(x, u, f1);
  const ComponentLoads<double> c = ground.component_loads(x, u);
  EXPECT_EQ(c.landing_gear.force.norm(), 0.0);
  EXPECT_LT(c.gear_penetration, -400.0);
  const double g = std::pow(p.mr_radius / (4.0 * c.rotor_height), 2);
  EXPECT_NEAR(c.ground_effect, g, 1e-15);
  EXPECT_LT(g, 1e-5);
  EXPECT_LT((f1 - f0).norm(), 1e-3 * f0.norm());
}

TEST(Ground, OptionOffIsThePapersModel) {
  // The ground fields do not enter the model without the option.
  HelicopterParameters p, q;
  q.gear_stiffness = 1e5;
  q.gear_z = 0.5;
  q.ground_altitude = 100.0;
  const Helicopter a(p), b(q);
  Eigen::VectorXd x = on_ground(a);
  const Eigen::VectorXd u = input(a);
  Eigen::VectorXd fa(a.n_states()), fb(b.n_states());
  a.derivatives(x, u, fa);
  b.derivatives(x, u, fb);
  EXPECT_EQ((fa - fb).norm(), 0.0);
  EXPECT_EQ(a.component_loads(x, u).landing_gear.force.norm(), 0.0);
}

TEST(Ground, CheesemanBennettInHover) {
  // At constant thrust in hover the inflow falls by the factor 1 - (R/4h)^2.
  HelicopterParameters p;
  const MainRotor ige(p, FlappingModel::QuasiSteady, true);
  const double h = 0.5 * p.mr_radius;
  const double g = ige.ground_coefficient<double>(h);
  EXPECT_NEAR(g, 0.25, 1e-12);
  EXPECT_NEAR(ground_effect_inflow<double>(0.05, 0.0, g), 0.05 * 0.75, 1e-15);
  // In forward flight the effect fades with (mu/lambda)^2 (Cheeseman & Bennett's form).
  EXPECT_NEAR(ground_effect_inflow<double>(0.05, 0.05 * 0.05, g), 0.05 * (1.0 - 0.25 * 0.5), 1e-15);
  // Held below 0.35 R: finite and C1.
  EXPECT_LT(ige.ground_coefficient<double>(0.0), 0.6);
  EXPECT_TRUE(std::isfinite(ige.ground_coefficient<double>(-1.0)));
}
