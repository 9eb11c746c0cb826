#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tmtrack/core/error.hpp"
#include "tmtrack/servo/rover.hpp"

namespace tmtrack {
namespace {

TEST(RoverFollow, DefaultsValidate) {
  EXPECT_NO_THROW(FollowerParams{}.validate());
  EXPECT_NO_THROW(AvoidParams{}.validate());
}

TEST(RoverFollow, HandComputedWheelSpeeds) {
  FollowerParams p;  // k_d = 1, k_θ = 2.5, b = 0.3, d_follow = 2
  // v = 1·(2.5 − 2) + 0.1 = 0.6; ω = 2.5·0.2 = 0.5; left/right = 0.6 ∓ 0.5·0.15 = 0.525 / 0.675.
  const WheelSpeeds w = follow_command(p, 0.2, 2.5, 0.1);
  EXPECT_NEAR(w.left, 0.525, 1e-12);
  EXPECT_NEAR(w.right, 0.675, 1e-12);
  // Saturation keeps the ratio: v = 3, ω = 0 → both 3, scaled to 1.5.
  const WheelSpeeds s = follow_command(p, 0.0, 5.0, 0.0);
  EXPECT_NEAR(s.left, 1.5, 1e-12);
  EXPECT_NEAR(s.right, 1.5, 1e-12);
}

TEST(RoverFollow, StaysInDistanceBand) {
  const FollowerParams p;
  const FollowResult r = simulate_follow(p, 0.5, 40.0, 0.05);
  EXPECT_EQ(r.steps, 800u);
  EXPECT_EQ(r.distance_band_violations, 0u);
  EXPECT_GT(r.min_distance_m, p.following_distance_m - p.distance_band_m);
  EXPECT_LT(r.max_distance_m, p.following_distance_m + p.distance_band_m);
  // With the exact object velocity as feed-forward the range stays within 2.000–2.001 m (measured).
  EXPECT_NEAR(r.min_distance_m, 2.0, 0.01);
  EXPECT_NEAR(r.max_distance_m, 2.0, 0.01);
}

TEST(RoverAvoid, VelocityObstacleHandCase) {
  // Obstacle 4 m ahead, static, combined radius 1: driving at it collides, sideways does not.
  EXPECT_TRUE(in_velocity_obstacle({0.0, 1.0}, {0.0, 0.0}, {0.0, 4.0}, {0.0, 0.0}, 1.0, 10.0));
  EXPECT_FALSE(in_velocity_obstacle({1.0, 0.0}, {0.0, 0.0}, {0.0, 4.0}, {0.0, 0.0}, 1.0, 10.0));
  // Beyond the horizon: 3 m to the disc edge at 1 m/s takes 3 s > 2 s.
  EXPECT_FALSE(in_velocity_obstacle({0.0, 1.0}, {0.0, 0.0}, {0.0, 4.0}, {0.0, 0.0}, 1.0, 2.0));
}

TEST(RoverAvoid, KeepsClearanceWhereStraightCollides) {
  const AvoidParams p;
  const AvoidResult straight = simulate_avoid(p, false, 30.0, 0.05);
  const AvoidResult avoided = simulate_avoid(p, true, 30.0, 0.05);
  EXPECT_LT(straight.min_clearance_m, 0.0);  // the crossing obstacle hits the rover
  EXPECT_GT(avoided.min_clearance_m, 0.1);  // measured 0.200 m (the safety margin); straight: −0.600 m
  EXPECT_TRUE(avoided.reached_goal);
}

TEST(RoverAvoid, InvalidFieldIsNamed) {
  AvoidParams p;
  p.heading_samples = 2;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("avoid.heading_samples"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tmtrack
