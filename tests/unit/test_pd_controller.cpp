#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "tmtrack/core/error.hpp"
#include "tmtrack/servo/pd_controller.hpp"

namespace tmtrack {
namespace {

PdParams hand_params() {
  PdParams p;
  p.kp = 10.0;
  p.kd = 2.0;
  p.dead_zone_rad = 0.0;
  p.derivative_time_constant_s = 0.0;
  p.max_force_n = 100.0;
  p.sample_time_s = 0.5;
  return p;
}

TEST(PdController, DefaultsValidate) { EXPECT_NO_THROW(PdParams{}.validate()); }

TEST(PdController, InvalidFieldIsNamed) {
  PdParams p;
  p.sample_time_s = 0.0;
  try {
    PdController c(p);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pd.sample_time_s"), std::string::npos) << e.what();
  }
}

TEST(PdController, ProportionalAndDerivativeHandComputed) {
  PdController c(hand_params());
  // k0: no previous angle, d = 0:          F = −10·0.1               = −1.0
  // k1: d = 2·(0.2 − 0.1)/0.5 = 0.4:       F = −(10·0.2 + 0.4)       = −2.4
  // k2: d = 0:                             F = −10·0.2               = −2.0
  EXPECT_DOUBLE_EQ(c.update(0.1), -1.0);
  EXPECT_DOUBLE_EQ(c.update(0.2), -2.4);
  EXPECT_DOUBLE_EQ(c.update(0.2), -2.0);
}

TEST(PdController, FilteredDerivativeHandComputed) {
  PdParams p = hand_params();
  p.derivative_time_constant_s = 0.5;  // d_k = (0.5·d_{k−1} + 2·Δα)/(0.5 + 0.5)
  PdController c(p);
  EXPECT_DOUBLE_EQ(c.update(0.1), -1.0);  // d = 0
  EXPECT_NEAR(c.update(0.2), -2.2, 1e-12);  // d = 0.2
  EXPECT_NEAR(c.update(0.2), -2.1, 1e-12);  // d = 0.1: the filter decays instead of dropping to 0
  EXPECT_NEAR(c.derivative_term(), 0.1, 1e-12);
}

TEST(PdController, DeadZoneGivesZero) {
  PdParams p = hand_params();
  p.dead_zone_rad = 0.05;
  PdController c(p);
  EXPECT_EQ(c.update(0.04), 0.0);
  EXPECT_EQ(c.update(-0.049), 0.0);
  EXPECT_EQ(c.firings(), 0u);
  // |α| = α0 is outside the dead zone ("while |α| ≥ α0"); d = 2·(−0.05 + 0.049)/0.5 = −0.004.
  EXPECT_NEAR(c.update(-0.05), 0.5 + 0.004, 1e-12);
}

TEST(PdController, Saturation) {
  PdParams p = hand_params();
  p.max_force_n = 1.0;
  PdController c(p);
  EXPECT_DOUBLE_EQ(c.update(0.5), -1.0);   // −5 clamped
  EXPECT_DOUBLE_EQ(c.update(-0.5), 1.0);   // +5 + derivative clamped
  // d = 2·(−0.05 + 0.5)/0.5 = 1.8: F = −(10·(−0.05) + 1.8) = −1.3, clamped to −1: the damping term wins.
  EXPECT_DOUBLE_EQ(c.update(-0.05), -1.0);
}

TEST(PdController, FiringCountAndImpulse) {
  PdParams p = hand_params();
  p.kd = 0.0;
  p.dead_zone_rad = 0.05;
  PdController c(p);
  const std::vector<double> angles{0.1, 0.1, 0.01, 0.1, 0.01, 0.01, 0.1};
  for (double a : angles) (void)c.update(a);
  EXPECT_EQ(c.firings(), 3u);       // valve opens at samples 0, 3 and 6
  EXPECT_EQ(c.active_steps(), 4u);  // samples 0, 1, 3, 6
  EXPECT_NEAR(c.impulse_n_s(), 4 * 1.0 * 0.5, 1e-12);
}

TEST(PdController, SignChangeIsANewFiring) {
  PdParams p = hand_params();
  p.kd = 0.0;
  PdController c(p);
  for (double a : {0.1, -0.1, -0.2, 0.1}) (void)c.update(a);
  EXPECT_EQ(c.firings(), 3u);  // −thruster, +thruster (held for two samples), −thruster
  EXPECT_EQ(c.active_steps(), 4u);
}

TEST(PdController, LostMeasurementGivesZeroAndNoKick) {
  PdController c(hand_params());
  (void)c.update(0.1);
  EXPECT_EQ(c.update(std::numeric_limits<double>::quiet_NaN()), 0.0);
  EXPECT_DOUBLE_EQ(c.update(0.3), -3.0);  // no derivative across the gap
  EXPECT_EQ(c.firings(), 2u);
}

}  // namespace
}  // namespace tmtrack
