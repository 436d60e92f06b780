// Trim on helices from C++: the trimmed state is an equilibrium of eq. (25).
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>

using namespace simmodheli;

TEST(Trim, HoverForwardFlightAndTurnAreEquilibria) {
  const Helicopter h(xcell60_parameters());
  const TrimResult* guess = nullptr;
  TrimResult prev;
  for (const TrimCondition c : {TrimCondition{0.0, 0.0, 0.0, 0.0, 10.0}, TrimCondition{6.0, 0.0, 0.0, 0.0, 10.0},
                                TrimCondition{6.0, 0.05, 0.3, 0.0, 10.0}}) {
    const TrimResult r = trim(h, c, guess);
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_LT(r.residual_norm, 1e-8);
    Eigen::VectorXd f(h.n_states());
    h.derivatives(r.x, r.u, f);
    for (int i = 0; i < h.n_states(); ++i) {
      if (i == rb::PSI)
        EXPECT_NEAR(f[i], c.turn_rate, 1e-12);
      else if (i == rb::X)
        EXPECT_NEAR(f[i], c.speed * std::cos(c.flight_path_angle), 1e-10);
      else if (i == rb::Z)
        EXPECT_NEAR(f[i], -c.speed * std::sin(c.flight_path_angle), 1e-10);
      else if (i != rb::Y)
        EXPECT_NEAR(f[i], 0.0, 1e-8) << h.state_names()[i];
    }
    prev = r;
    guess = &prev;
  }
}

TEST(Trim, StartedAtASolutionItSucceeds) {
  // From its own solution Powell's method cannot improve ("not making progress"): the
  // equations hold, so it is a trim (an airframe that differs only in its inertias has the
  // same hover trim, which is how a parameter fit meets this).
  const Helicopter h(xcell60_parameters());
  const TrimCondition c{0.0, 0.0, 0.0, 0.0, 10.0};
  const TrimResult first = trim(h, c);
  ASSERT_TRUE(first.success) << first.message;
  HelicopterParameters p = xcell60_parameters();
  p.Ixx *= 1.1;
  const Helicopter other(p);
  const TrimResult again = trim(other, c, &first);
  EXPECT_TRUE(again.success) << again.message;
  EXPECT_LT(again.residual_norm, 1e-8);
}

TEST(Trim, BadConditionsAndFailures) {
  const Helicopter h(xcell60_parameters());
  EXPECT_THROW(trim(h, TrimCondition{-1.0}), std::invalid_argument);
  TrimCondition c;
  c.speed = 5.0;
  const TrimResult r = trim(h, c, nullptr, 1e-10, 2);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("too many function evaluations"), std::string::npos) << r.message;
  EXPECT_EQ(r.residual_names.size(), static_cast<size_t>(r.residuals.size()));
}

// Issue 13: a guess is checked as an initial state is (sizes, bounds), by name.
TEST(Trim, GuessBeyondTheStateBoundsIsRefusedByName) {
  const Helicopter h(xcell60_parameters());
  TrimResult guess = trim(h, TrimCondition{});
  ASSERT_TRUE(guess.success) << guess.message;
  guess.x[3] = 1e4;  // p [rad/s]
  try {
    trim(h, TrimCondition{}, &guess);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("trim: guess.x[3] (p) = 10000 rad/s is beyond the bound", 0), 0u) << e.what();
  }
  guess.x.conservativeResize(5);
  EXPECT_THROW(trim(h, TrimCondition{}, &guess), std::invalid_argument);
}

// The trim solver does not depend on what the heap held before it. Eigen 3.4.0's r1updt
// (the QR update of HybridNonLinearSolver's Broyden steps) left the Givens rotation of a
// zero spike element uninitialised (and overwrote another with the identity), so a solve
// could fail with a NaN, or converge elsewhere, after the heap had held other values;
// simmodheli/detail/eigen_r1updt_fix.hpp specializes r1updt with the fix, and trim.cpp
// includes it. Freed blocks of the sizes the solver's vectors take are filled with NaN,
// 1e300, zeros and -3.7 before each solve: every result must be the same, bit for bit.
#include <simmodheli/detail/eigen_r1updt_fix.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace {
void poison_heap(double value) {
  std::vector<std::vector<Eigen::JacobiRotation<double>>> rotations;
  std::vector<std::vector<double>> doubles;
  for (int n = 1; n <= 48; ++n)
    for (int copies = 0; copies < 8; ++copies) {
      rotations.emplace_back(static_cast<std::size_t>(n), Eigen::JacobiRotation<double>(value, value));
      doubles.emplace_back(static_cast<std::size_t>(2 * n), value);
    }
}

// f = (x0^2 - 2, x1 - 1, x2^3 - 8) from (1, 1, 1): x1 is solved from the start, so every
// step leaves it alone and the Broyden update's spike has an exact zero (w[1] = 0), the
// case Eigen 3.4.0's r1updt got wrong.
struct Decoupled {
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    f.resize(3);
    f << x[0] * x[0] - 2.0, x[1] - 1.0, x[2] * x[2] * x[2] - 8.0;
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& J) const {
    J.setZero(3, 3);
    J(0, 0) = 2.0 * x[0];
    J(1, 1) = 1.0;
    J(2, 2) = 3.0 * x[2] * x[2];
    return 0;
  }
};
}  // namespace

TEST(TrimSolver, ABroydenStepWithAZeroSpikeElementUsesNoUninitialisedRotation) {
  std::vector<Eigen::VectorXd> results;
  for (double garbage : {std::numeric_limits<double>::quiet_NaN(), 1e300, 0.0, -3.7}) {
    Decoupled f;
    Eigen::HybridNonLinearSolver<Decoupled> solver(f);
    solver.parameters.xtol = 1e-12;
    Eigen::VectorXd x = Eigen::Vector3d::Ones();
    poison_heap(garbage);
    const int status = solver.solve(x);
    EXPECT_EQ(status, Eigen::HybridNonLinearSolverSpace::RelativeErrorTooSmall) << "garbage " << garbage;
    EXPECT_NEAR(x[0], std::sqrt(2.0), 1e-10) << "garbage " << garbage;
    EXPECT_EQ(x[1], 1.0);
    EXPECT_NEAR(x[2], 2.0, 1e-10) << "garbage " << garbage;
    results.push_back(x);
  }
  for (const auto& x : results) EXPECT_EQ(x, results[0]);
}

TEST(TrimSolver, TheTrimDoesNotDependOnWhatTheHeapHeld) {
  std::vector<std::pair<ModelOptions, TrimCondition>> cases;
  const ModelOptions paper{FlappingModel::Dynamic, FlybarModel::SecondOrder};
  for (double speed : {0.0, 2.0, 5.0, 10.0, 20.0}) {
    TrimCondition c;
    c.speed = speed;
    c.altitude = 10.0;
    cases.push_back({paper, c});
  }
  ModelOptions grounded = paper;
  grounded.ground = true;
  TrimCondition low;
  low.altitude = 1.0;
  cases.push_back({grounded, low});
  ModelOptions governed = paper;
  governed.rotor_speed = RotorSpeedModel::Governed;
  TrimCondition cruise;
  cruise.speed = 5.0;
  cases.push_back({governed, cruise});
  for (const auto& [options, condition] : cases) {
    const Helicopter heli(xcell60_parameters(), options);
    std::vector<TrimResult> results;
    for (double garbage : {std::numeric_limits<double>::quiet_NaN(), 1e300, 0.0, -3.7}) {
      poison_heap(garbage);
      results.push_back(trim(heli, condition));
    }
    for (const TrimResult& r : results) {
      ASSERT_TRUE(r.success) << "speed " << condition.speed << ", ground " << options.ground << ": " << r.message;
      EXPECT_EQ(r.x, results[0].x) << "speed " << condition.speed;
      EXPECT_EQ(r.u, results[0].u) << "speed " << condition.speed;
      EXPECT_EQ(r.iterations, results[0].iterations);
    }
  }
}

TEST(Trim, AConvergedIterateMustBeAFlyingHelicopter) {
  // Inputs beyond the actuator limits: refused unless allowed, and named either way.
  const Helicopter h(xcell60_parameters());
  // theta1s about 29 deg (at 10 rad/s, a 0.5 m radius, the vortex-ring model's inflow at the
  // tilted disc leaves no trim from the default start)
  const TrimCondition turn{5.0, 0.0, 9.0, 0.0, 0.0};
  const TrimResult r = trim(h, turn);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("beyond its actuator limit"), std::string::npos) << r.message;
  EXPECT_NE(r.beyond_limits.find("theta1s"), std::string::npos) << r.beyond_limits;
  const TrimResult allowed = trim(h, turn, nullptr, 1e-10, 2000, TrimChecks{true, false});
  EXPECT_TRUE(allowed.success) << allowed.message;
  EXPECT_EQ(allowed.beyond_limits, r.beyond_limits);
  // A converged iterate outside the model's state bounds is no trim.
  ModelOptions governed{FlappingModel::Dynamic, FlybarModel::SecondOrder};
  governed.rotor_speed = RotorSpeedModel::Governed;
  const TrimResult fast = trim(Helicopter(xcell60_parameters(), governed), TrimCondition{70.0});
  // (With the engine behind its one-way clutch, which cannot drive a rotor turning backwards,
  // Powell's method makes no progress here: no trim.)
  EXPECT_FALSE(fast.success);
  // A converged iterate beyond a state bound: the free rotor of the X-Treme (the struct's
  // defaults) at 40 m/s converges to the rotor turning backwards (omega about -175 rad/s),
  // a root of the equations but no state of the model; refused by that bound, by name.
  ModelOptions free_rotor{FlappingModel::Dynamic, FlybarModel::SecondOrder};
  free_rotor.rotor_speed = RotorSpeedModel::Free;
  const Helicopter free_model(HelicopterParameters{}, free_rotor);
  const TrimResult backwards = trim(free_model, TrimCondition{40.0});
  EXPECT_FALSE(backwards.success);
  EXPECT_NE(backwards.message.find("converged"), std::string::npos) << backwards.message;
  EXPECT_NE(backwards.message.find("state omega = -"), std::string::npos) << backwards.message;
  EXPECT_NE(backwards.message.find("outside the bound 0 < omega"), std::string::npos) << backwards.message;
  EXPECT_LT(backwards.x[free_model.rotor_speed_offset()], 0.0);  // the last iterate, for inspection
  // Within every check: a trim, with nothing beyond the limits.
  const TrimResult level = trim(h, TrimCondition{5.0});
  EXPECT_TRUE(level.success) << level.message;
  EXPECT_TRUE(level.beyond_limits.empty());
}
