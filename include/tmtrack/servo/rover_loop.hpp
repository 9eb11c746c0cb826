#pragma once
/// @file
/// The rover behaviours of Mishra et al. 2013, Section IV, as closed loops on the rendered `ground` scene: each
/// step renders the rover camera's image at the rover's pose (`GroundRenderer`), tracks the crate (`rtm` with
/// ground-plane template resizing by default), turns the tracked box into a ground position, filters it with a
/// constant-velocity Kalman filter, commands the wheels (`follow_command` or velocity obstacles + `drive_command`)
/// and integrates the rover's kinematics. Description and measured numbers: docs/servo.md.
///
/// World frame: that of the ground scene (x right, y forward from the scene's camera foot, metres; the rover starts
/// at the origin heading along +y, θ = π/2). Headings from +x, counter-clockwise; a bearing is the angle of the
/// object from the rover's heading, positive to the left.
///
/// Perception (one loop, two strategies, `RoverPerception`):
/// - `tracker`: the tracker is initialised on the true box in the first frame (the object's template is given, as in
///   the paper's follower: "an object whose template has been provided as an input"). Per frame, while the tracker
///   reports `tracking` or `reacquired`, the bottom-centre pixel of its box is mapped to the ground through the
///   rover's `GroundCamera` (the front bottom edge; half the crate's depth is added along the line of sight to reach
///   its footprint centre), then to the world with the rover's pose, and corrects a Kalman filter on world positions
///   (`KalmanFilter` with metres and steps as units). While it coasts or is lost, the filter's prediction is used.
/// - `truth`: the object's true position and velocity (pure geometry, nothing rendered): separates the controller's
///   effects from the tracker's.

#include <atomic>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/core/track_result.hpp"
#include "tmtrack/servo/rover.hpp"
#include "tmtrack/sim/ground.hpp"

namespace tmtrack {

/// Which behaviour a loop simulates.
enum class RoverBehaviour {
  follow,  ///< follow a crate that drives straight, then along a circle, holding the distance band
  avoid,   ///< drive to a goal while a crate crosses on a collision course
};
template <>
std::span<const std::string_view> enum_names<RoverBehaviour>();

/// Where the loop's object position and velocity come from (see the file comment).
enum class RoverPerception {
  tracker,  ///< render → track → ground point → Kalman filter
  truth,    ///< the true position and velocity (nothing rendered)
};
template <>
std::span<const std::string_view> enum_names<RoverPerception>();

/// The rover scene's default appearance: `GroundSceneParams` with 1 sample per pixel (the rover renders every frame
/// in full) and the scene's own clutter off (the loop places its own, `RoverLoopParams::clutter_*`).
GroundSceneParams rover_scene_defaults();

/// Parameters of the closed-loop simulations. Config section `rover`; `follow`, `avoid` and `scene` (the `ground`
/// scene) are not visited here: sections `follow`, `avoid` and `ground`.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params rover` prints them).
struct RoverLoopParams {
  // --- Loop ---
  RoverPerception perception = RoverPerception::tracker;
  std::string tracker = "rtm";
  double dt_s = 0.05;
  double duration_s = 40.0;
  int image_width = 640;
  int image_height = 480;
  int seed = 1;
  int clutter_box_count = 3;
  int clutter_disc_count = 60;
  double clutter_clearance_m = 1.5;

  // --- Perception ---
  double kalman_acceleration_m_s2 = 1.0;
  double kalman_measurement_m = 0.05;
  double kalman_initial_velocity_m_s = 1.0;

  // --- Follow scenario ---
  double object_speed_m_s = 0.5;
  double straight_m = 4.0;
  double turn_radius_m = 4.0;
  double settle_s = 3.0;

  // --- Avoid scenario ---
  double goal_x_m = 0.0;
  double goal_y_m = 14.0;
  double obstacle_start_x_m = -3.0;
  double obstacle_start_y_m = 8.1;
  double obstacle_velocity_x_m_s = 0.5;
  double obstacle_velocity_y_m_s = -0.35;
  bool avoidance = true;
  int stable_after_frames = 10;

  /// Behaviour parameters (sections `follow`, `avoid`) and the scene (section `ground`); not visited here.
  FollowerParams follow;
  AvoidParams avoid;
  GroundSceneParams scene = rover_scene_defaults();

  void visit(FieldVisitor& v);
  /// Throws `Error` naming the field (prefixed "rover.", "follow.", "avoid." or "ground."), its value and the rule.
  void validate() const;
};

/// One control step.
struct RoverStep {
  std::size_t index = 0;            ///< 0-based step
  double t_s = 0.0;                 ///< time, s
  GroundPose rover;                 ///< the rover (its camera) at the start of the step
  Vec2 object;                      ///< true object position, world, m
  Vec2 object_velocity;             ///< true object velocity, m/s
  Vec2 measured{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
                                    ///< this frame's measured position (NaN when none)
  Vec2 estimate;                    ///< the position the controller used (Kalman, or the truth)
  Vec2 estimate_velocity;           ///< the velocity the controller used, m/s
  bool has_estimate = false;        ///< false only before the first measurement
  Status status = Status::lost;     ///< the tracker's status (`truth`: tracking)
  double score = std::numeric_limits<double>::quiet_NaN();  ///< the tracker's confidence (`truth`: NaN)
  std::optional<Box> box;           ///< the tracked box (tracker perception)
  std::optional<Box> true_box;      ///< the object's true box when it is at least partly visible (tracker)
  double visible_fraction = 0.0;    ///< of the object in the image (`truth`: NaN, nothing rendered)
  bool avoiding = false;            ///< VO engaged this step (avoid)
  WheelSpeeds wheels;               ///< commanded wheel speeds, m/s
  double speed_m_s = 0.0;           ///< forward speed from the wheels
  double turn_rate_rad_s = 0.0;     ///< ω from the wheels, counter-clockwise positive
  double distance_m = 0.0;          ///< true distance rover–object centre, m
  double clearance_m = 0.0;         ///< true distance − robot radius − obstacle radius, m
};

/// The outcome of one run.
struct RoverLoopResult {
  RoverBehaviour behaviour = RoverBehaviour::follow;
  RoverPerception perception = RoverPerception::tracker;
  std::string tracker;                       ///< the tracker used (empty for `truth`)
  std::vector<RoverStep> steps;
  std::size_t frames = 0;
  std::size_t frames_tracked = 0;            ///< steps with a measurement (`truth`: every step)
  std::size_t frames_visible = 0;            ///< steps with the object at least half visible (`truth`: 0)
  /// Follow: steps at t ≥ settle_s with |distance − following_distance| > band; and over every step.
  std::size_t distance_band_violations = 0;
  std::size_t distance_band_violations_total = 0;
  std::size_t settled_steps = 0;             ///< follow: steps at t ≥ settle_s (what the figures below cover)
  /// Follow: the true distance's range over steps at t ≥ settle_s; none when no step got there (a run stopped
  /// before settle_s) and for avoid.
  std::optional<double> min_distance_m;
  std::optional<double> max_distance_m;
  std::optional<double> max_position_error_m;  ///< max |estimate − truth| over steps with an estimate; none if none
  double min_clearance_m = 0.0;              ///< avoid: min over steps of the clearance
  double obstacle_radius_m = 0.0;            ///< avoid: the crate's footprint half-diagonal
  bool reached_goal = false;                 ///< avoid
  std::optional<std::size_t> engaged_step;   ///< avoid: the first step with VO engaged
  bool interrupted = false;                  ///< stopped by `stop` before the end; the figures cover `steps`
};

/// Runs one loop (see the file comment). `tracker_overrides` are passed to `create_tracker` on top of the loop's
/// rtm defaults. `on_step` (optional) sees each step as it completes, with the rendered image (empty for `truth`).
/// When `stop` is set and becomes true (e.g. from a SIGINT handler), the loop ends after the current step.
/// Throws `Error` for invalid parameters or an unknown tracker.
RoverLoopResult run_rover_loop(RoverBehaviour behaviour, const RoverLoopParams& params,
                               const ParamMap& tracker_overrides = {},
                               const std::function<void(const RoverStep&, const cv::Mat&)>& on_step = {},
                               const std::atomic<bool>* stop = nullptr);

}  // namespace tmtrack
