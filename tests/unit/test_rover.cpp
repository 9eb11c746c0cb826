#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tmtrack/core/error.hpp"
#include "tmtrack/servo/rover.hpp"
#include "tmtrack/servo/rover_loop.hpp"
#include "tmtrack/sim/ground.hpp"

namespace tmtrack {
namespace {

TEST(RoverFollow, DefaultsValidate) {
  EXPECT_NO_THROW(FollowerParams{}.validate());
  EXPECT_NO_THROW(AvoidParams{}.validate());
  EXPECT_NO_THROW(RoverLoopParams{}.validate());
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

TEST(RoverFollow, TruthPerceptionStaysInDistanceBand) {
  // The closed loop with the true position and velocity (nothing rendered): the controller alone.
  RoverLoopParams p;
  p.perception = RoverPerception::truth;
  const RoverLoopResult r = run_rover_loop(RoverBehaviour::follow, p);
  EXPECT_EQ(r.frames, 800u);
  EXPECT_EQ(r.frames_tracked, 800u);
  EXPECT_EQ(r.distance_band_violations_total, 0u);
  // With the exact object velocity as feed-forward the range stays within 2.000–2.001 m (measured).
  ASSERT_TRUE(r.min_distance_m && r.max_distance_m && r.max_position_error_m);
  EXPECT_NEAR(*r.min_distance_m, 2.0, 0.01);
  EXPECT_NEAR(*r.max_distance_m, 2.0, 0.01);
  EXPECT_EQ(*r.max_position_error_m, 0.0);
}

TEST(RoverFrames, CameraAndWorldFramesAreInverse) {
  const GroundPose pose{1.5, -2.0, 0.7};
  const GroundPoint w{3.0, 4.0, 0.25};
  const GroundPoint c = to_camera_frame(pose, w);
  const GroundPoint back = to_world_frame(pose, c);
  EXPECT_NEAR(back.x, w.x, 1e-12);
  EXPECT_NEAR(back.y, w.y, 1e-12);
  EXPECT_EQ(back.z, w.z);
  // Heading along +x: a point 2 m ahead and 1 m to the left is at camera (−1, 2).
  const GroundPoint ahead = to_camera_frame({0.0, 0.0, 0.0}, {2.0, 1.0, 0.0});
  EXPECT_NEAR(ahead.x, -1.0, 1e-12);
  EXPECT_NEAR(ahead.y, 2.0, 1e-12);
}

TEST(RoverAvoid, VelocityObstacleHandCase) {
  // Obstacle 4 m ahead, static, combined radius 1: driving at it collides, sideways does not.
  EXPECT_TRUE(in_velocity_obstacle({0.0, 1.0}, {0.0, 0.0}, {0.0, 4.0}, {0.0, 0.0}, 1.0, 10.0));
  EXPECT_FALSE(in_velocity_obstacle({1.0, 0.0}, {0.0, 0.0}, {0.0, 4.0}, {0.0, 0.0}, 1.0, 10.0));
  // Beyond the horizon: 3 m to the disc edge at 1 m/s takes 3 s > 2 s.
  EXPECT_FALSE(in_velocity_obstacle({0.0, 1.0}, {0.0, 0.0}, {0.0, 4.0}, {0.0, 0.0}, 1.0, 2.0));
}

TEST(RoverAvoid, HandComputedDriveCommand) {
  const AvoidParams p;  // k_θ = 3, b = 0.3, wheel limit 1.5
  // Along the heading: both wheels at the speed.
  const WheelSpeeds straight = drive_command(p, {0.0, 1.0}, std::numbers::pi / 2.0);
  EXPECT_NEAR(straight.left, 1.0, 1e-12);
  EXPECT_NEAR(straight.right, 1.0, 1e-12);
  // 90° to the right: no forward speed, ω = 3·(−π/2), wheels ±ω·b/2 = ±0.7069.
  const WheelSpeeds turn = drive_command(p, {1.0, 0.0}, std::numbers::pi / 2.0);
  EXPECT_NEAR(turn.left, 1.5 * std::numbers::pi / 2.0 * 0.3, 1e-12);
  EXPECT_NEAR(turn.right, -1.5 * std::numbers::pi / 2.0 * 0.3, 1e-12);
  const WheelSpeeds stop = drive_command(p, {0.0, 0.0}, 1.0);
  EXPECT_EQ(stop.left, 0.0);
  EXPECT_EQ(stop.right, 0.0);
}

TEST(RoverAvoid, TruthPerceptionKeepsClearanceWhereStraightCollides) {
  RoverLoopParams p;
  p.perception = RoverPerception::truth;
  const RoverLoopResult avoided = run_rover_loop(RoverBehaviour::avoid, p);
  p.avoidance = false;
  const RoverLoopResult straight = run_rover_loop(RoverBehaviour::avoid, p);
  EXPECT_LT(straight.min_clearance_m, 0.0);  // the crossing crate hits the rover
  EXPECT_FALSE(straight.engaged_step.has_value());
  // The differential drive turns while VO replans each step, so the clearance may dip slightly under the margin.
  EXPECT_GT(avoided.min_clearance_m, p.avoid.safety_margin_m - 0.05);
  EXPECT_TRUE(avoided.reached_goal);
  ASSERT_TRUE(avoided.engaged_step.has_value());
  EXPECT_EQ(*avoided.engaged_step, static_cast<std::size_t>(p.stable_after_frames - 1));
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
  RoverLoopParams loop;
  loop.stable_after_frames = 0;
  EXPECT_THROW(loop.validate(), Error);
  loop = {};
  loop.follow.distance_band_m = -1.0;
  try {
    loop.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("follow.distance_band_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tmtrack
