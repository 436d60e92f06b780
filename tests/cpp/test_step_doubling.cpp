// The adaptive ETDRK4's step-doubling mode (numerics/step_doubling.hpp): an episode's checks
// at every doubled step for its first ones, then every 2nd, 4th, ... up to every 16th; the
// halves alone only between checks and at the base step's own rung; the scale of their
// estimates from the checks, clamped and lowered at most by half; the exit where the one
// step passes, and the early check where the halves say it would.
#include <gtest/gtest.h>

#include <simmodheli/numerics/step_doubling.hpp>

#include <cmath>
#include <limits>

namespace simmodheli {
namespace {

constexpr double kStay = 1.0;  // Richardson's error norm of a check that stays (15 * 1 > 0.2)

// A check of base-step halves (rung 1) with Richardson's norm e and the halves' norms h.
void check(StepDoubling& d, double e, double h) {
  d.calibrate(e, h, h, 1);
  d.check_accepted(e);
}

TEST(StepDoubling, ChecksThinOutWhileTheModeStays) {
  StepDoubling d;
  EXPECT_FALSE(d.active());
  EXPECT_FALSE(d.halves_alone(0));
  check(d, kStay, 0.5);  // enters the mode: checks at every doubled step
  EXPECT_TRUE(d.active());
  EXPECT_EQ(d.check_interval(), 1 - StepDoubling::kChecksBeforeCalibrated);
  // The intervals at the successive checks, and the halves alone between them.
  const int expected[] = {0, 1, 2, 4, 8, 16, 16};
  for (int want : expected) {
    check(d, kStay, 0.5);
    EXPECT_EQ(d.check_interval(), want);
    int alone = 0;
    while (d.halves_alone(0)) {
      EXPECT_FALSE(d.halves_alone(1));   // only at the base step
      d.halves_accepted(0.5, 0.5, 0.5);  // neither passes: no early check
      ++alone;
      ASSERT_LT(alone, StepDoubling::kMaxCheckInterval);
    }
    EXPECT_EQ(alone, std::max(want - 1, 0));
  }
}

TEST(StepDoubling, TheCalibrationIsClampedAndFallsAtMostByHalf) {
  StepDoubling d;
  check(d, 0.3, 3.0);  // entering: the ratio alone, 0.1
  EXPECT_DOUBLE_EQ(d.calibration(), 0.1);
  check(d, 0.3, 300.0);  // staying: 0.001, but at most halved
  EXPECT_DOUBLE_EQ(d.calibration(), 0.05);
  check(d, 0.3, 0.1);  // above 1: 1
  EXPECT_DOUBLE_EQ(d.calibration(), 1.0);
  check(d, 0.3, 0.0);  // the halves' estimates vanished: not finite, 1
  EXPECT_DOUBLE_EQ(d.calibration(), 1.0);
  StepDoubling fresh;
  check(fresh, 0.3, 3000.0);  // a new episode: the floor
  EXPECT_DOUBLE_EQ(fresh.calibration(), StepDoubling::kMinCalibration);
  EXPECT_DOUBLE_EQ(fresh.scaled(2.0, 3.0), 3.0 * StepDoubling::kMinCalibration);
  // A check of halves of another rung: the halves do not go alone at the base step.
  fresh.calibrate(0.3, 1.0, 1.0, 2);
  fresh.check_accepted(0.3);
  for (int i = 0; i < 3; ++i) check(fresh, 0.3, 1.0);
  EXPECT_TRUE(fresh.halves_alone(0));
  fresh.calibrate(0.3, 1.0, 1.0, 2);
  EXPECT_FALSE(fresh.halves_alone(0));
}

TEST(StepDoubling, TheModeEndsWhereTheOneStepPasses) {
  StepDoubling d;
  for (int i = 0; i < 5; ++i) check(d, kStay, 0.5);
  ASSERT_TRUE(d.halves_alone(0));
  // The halves say the one step would pass: the next step is a check.
  d.halves_accepted(StepDoubling::kDoublingExit / StepDoubling::kRichardsonDivisor, 0.9, 0.9);
  EXPECT_FALSE(d.halves_alone(0));
  check(d, StepDoubling::kDoublingExit / StepDoubling::kRichardsonDivisor, 0.5);  // the one step passes
  EXPECT_FALSE(d.active());
  for (int i = 0; i < 5; ++i) check(d, kStay, 0.5);
  ASSERT_TRUE(d.halves_alone(0));
  d.halves_accepted(0.5, 1.0 / StepDoubling::kEmbeddedPerHalving, 0.1);  // or their embedded estimates
  EXPECT_FALSE(d.halves_alone(0));
  d.end();  // a restart elsewhere
  EXPECT_FALSE(d.active());
}

}  // namespace
}  // namespace simmodheli
