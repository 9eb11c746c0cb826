// The rover behaviours of Mishra et al. 2013, Section IV, in closed loop on the rendered ground scene: the camera
// rides on the rover (GroundRenderer::render(pose, ...)), rtm tracks the crate, the Kalman filter on the ground
// feeds the follower and the velocity obstacles. Each loop runs on two seeds (the defaults were tuned on seed 1).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/servo/rover_loop.hpp"
#include "tmtrack/sim/ground.hpp"

namespace tmtrack {
namespace {

GroundSceneParams clean_scene() {
  GroundSceneParams p = rover_scene_defaults();
  p.noise_sigma = 0.0;
  return p;
}

TEST(RoverCamera, ScenePoseMatchesTheFixedCamera) {
  // The pose (0, 0, π/2) is the scene's fixed camera; cos(π/2) ≠ 0 in floating point moves world points by
  // ~1e-16 m, so the two paths agree to rounding, not bit for bit.
  GroundSceneParams p = clean_scene();
  p.clutter_box_count = 3;
  p.clutter_patch_count = 14;
  const cv::Size size{320, 240};
  const GroundRenderer renderer(p, size, 4);
  const GroundView view{0.2, 3.0};
  cv::RNG a(1), b(1);
  const cv::Mat fixed = renderer.render(view, a);
  const cv::Mat moving = renderer.render(GroundPose{}, view, b);
  cv::Mat diff;
  cv::absdiff(fixed, moving, diff);
  double worst = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
  EXPECT_LE(worst, 1.0);
  const Box f = ground_object_box(p, view, size);
  const Box m = ground_object_box(p, view, size, GroundPose{});
  EXPECT_NEAR(f.x, m.x, 1e-9);
  EXPECT_NEAR(f.y, m.y, 1e-9);
  EXPECT_NEAR(f.width, m.width, 1e-9);
  EXPECT_NEAR(f.height, m.height, 1e-9);
  EXPECT_NEAR(renderer.visible_fraction(view), renderer.visible_fraction(GroundPose{}, view), 1e-12);
}

TEST(RoverCamera, GroundDiscStaysFixedInTheWorld) {
  // One bright disc at (1, 4): from every pose it is drawn where the pose's camera projects its centre.
  GroundLayout layout;
  layout.discs.push_back({1.0, 4.0, 0.3, {250.0, 10.0, 250.0}});
  const cv::Size size{640, 480};
  const GroundRenderer renderer(clean_scene(), size, 1, layout);
  const GroundView far_away{-50.0, -50.0};  // behind every pose below
  for (const GroundPose pose : {GroundPose{}, GroundPose{0.0, 1.0, std::numbers::pi / 2.0},
                                GroundPose{0.5, 0.5, 1.2}, GroundPose{-1.0, 2.0, 0.4}}) {
    cv::RNG noise(1);
    const cv::Mat image = renderer.render(pose, far_away, noise);
    const Point centre = renderer.camera().project(to_camera_frame(pose, {1.0, 4.0, 0.0}));
    ASSERT_TRUE(centre.x >= 0 && centre.x < size.width && centre.y >= 0 && centre.y < size.height)
        << "pose " << pose.x_m << ", " << pose.y_m << ", " << pose.heading_rad;
    const cv::Vec3b c = image.at<cv::Vec3b>(static_cast<int>(centre.y), static_cast<int>(centre.x));
    EXPECT_EQ(c, cv::Vec3b(250, 10, 250)) << "pose " << pose.x_m << ", " << pose.y_m << ", " << pose.heading_rad;
  }
}

TEST(RoverCamera, TruthBoxFitsTheRenderedTargetFromATurnedPose) {
  const cv::Size size{640, 480};
  const GroundSceneParams p = clean_scene();
  const GroundRenderer renderer(p, size, 2);
  const GroundPose pose{0.5, 0.5, 1.2};
  const GroundView view{1.0, 3.0};
  cv::RNG a(1), b(1);
  const cv::Mat with = renderer.render(pose, view, a);
  const cv::Mat without = renderer.render(pose, GroundView{-50.0, -50.0}, b);
  cv::Mat diff, mask;
  cv::absdiff(with, without, diff);
  cv::cvtColor(diff, mask, cv::COLOR_BGR2GRAY);
  const cv::Rect changed = cv::boundingRect(mask > 0);
  const Box truth = ground_object_box(p, view, size, pose);
  EXPECT_NEAR(changed.x, truth.x, 1.0);
  EXPECT_NEAR(changed.y, truth.y, 1.0);
  EXPECT_NEAR(changed.x + changed.width, truth.x + truth.width, 1.0);
  EXPECT_NEAR(changed.y + changed.height, truth.y + truth.height, 1.0);
  EXPECT_GT(renderer.visible_fraction(pose, view), 0.99);
  EXPECT_EQ(renderer.visible_fraction(pose, GroundView{-50.0, -50.0}), 0.0);
  EXPECT_THROW((void)ground_object_box(p, GroundView{-50.0, -50.0}, size, pose), Error);
}

class RoverLoopSeed : public ::testing::TestWithParam<int> {};

// Follower with rtm perception over the whole default run (40 s: 4 m straight, then the left circle as the crate
// turns, its faces darkening as they turn from the sun): after the settling time (RoverLoopParams::settle_s = 3 s:
// the Kalman velocity starts at rest, so the crate first pulls away) the distance never leaves the 2 ± 0.5 m band.
// rtm keeps the crate through the turn thanks to its correction on a slow score decay (`rtm.correction_on_decay`).
TEST_P(RoverLoopSeed, FollowerWithRtmStaysInItsDistanceBand) {
  RoverLoopParams p;
  p.seed = GetParam();
  const RoverLoopResult r = run_rover_loop(RoverBehaviour::follow, p);
  EXPECT_EQ(r.tracker, "rtm");
  EXPECT_EQ(r.frames, 800u);
  EXPECT_EQ(r.distance_band_violations, 0u);
  ASSERT_TRUE(r.min_distance_m && r.max_distance_m);
  EXPECT_GT(*r.min_distance_m, p.follow.following_distance_m - p.follow.distance_band_m);
  EXPECT_LT(*r.max_distance_m, p.follow.following_distance_m + p.follow.distance_band_m);
  EXPECT_GE(r.frames_tracked, 760u);  // at least 95 % of the frames measured (seed 1: all 800)
  ASSERT_TRUE(r.max_position_error_m);
  EXPECT_LT(*r.max_position_error_m, 0.5);
}

// Avoidance with rtm perception: the crate crosses the straight route to the goal; driving straight collides,
// with velocity obstacles engaged once the track is stable the clearance stays above the safety margin less a
// tolerance of 0.1 m (the estimate's error and the differential drive's lag).
TEST_P(RoverLoopSeed, AvoidanceWithRtmKeepsClearanceWhereStraightCollides) {
  RoverLoopParams p;
  p.seed = GetParam();
  const RoverLoopResult avoided = run_rover_loop(RoverBehaviour::avoid, p);
  RoverLoopParams straight_params = p;
  straight_params.avoidance = false;
  straight_params.perception = RoverPerception::truth;  // driving straight ignores what it sees
  const RoverLoopResult straight = run_rover_loop(RoverBehaviour::avoid, straight_params);
  EXPECT_LT(straight.min_clearance_m, 0.0);
  EXPECT_GT(avoided.min_clearance_m, p.avoid.safety_margin_m - 0.1);
  EXPECT_TRUE(avoided.reached_goal);
  ASSERT_TRUE(avoided.engaged_step.has_value());
  EXPECT_LE(*avoided.engaged_step, 20u);  // stable after 10 measured frames
}

INSTANTIATE_TEST_SUITE_P(Seeds, RoverLoopSeed, ::testing::Values(1, 2));

}  // namespace
}  // namespace tmtrack
