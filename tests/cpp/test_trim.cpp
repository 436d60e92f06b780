// Trim on helices from C++: the trimmed state is an equilibrium of eq. (25).
#include <gtest/gtest.h>

#include <simmodheli/analysis/trim.hpp>

using namespace simmodheli;

TEST(Trim, HoverForwardFlightAndTurnAreEquilibria) {
  const Helicopter h(HelicopterParameters{});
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
      if (i == rb::PSI) EXPECT_NEAR(f[i], c.turn_rate, 1e-12);
      else if (i == rb::X) EXPECT_NEAR(f[i], c.speed * std::cos(c.flight_path_angle), 1e-10);
      else if (i == rb::Z) EXPECT_NEAR(f[i], -c.speed * std::sin(c.flight_path_angle), 1e-10);
      else if (i != rb::Y) EXPECT_NEAR(f[i], 0.0, 1e-8) << h.state_names()[i];
    }
    prev = r;
    guess = &prev;
  }
}

TEST(Trim, BadConditionsAndFailures) {
  const Helicopter h(HelicopterParameters{});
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
  const Helicopter h(HelicopterParameters{});
  TrimResult guess = trim(h, TrimCondition{});
  ASSERT_TRUE(guess.success) << guess.message;
  guess.x[3] = 1e4;  // p [rad/s]
  try {
    trim(h, TrimCondition{}, &guess);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("trim: guess.x[3] (p) = 10000 rad/s is beyond the bound", 0), 0u)
        << e.what();
  }
  guess.x.conservativeResize(5);
  EXPECT_THROW(trim(h, TrimCondition{}, &guess), std::invalid_argument);
}
