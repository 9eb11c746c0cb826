#pragma once
/// @file
/// Rover behaviours on a tracked object (Mishra et al. 2013, Section IV): the commands of an object follower for a
/// differential-drive rover and of obstacle avoidance with velocity obstacles (Fiorini & Shiller 1998). The closed
/// loops that feed them from a tracker (render → track → command → kinematics) are in `servo/rover_loop.hpp`.
///
/// Ground frame: x right, y forward (as ground_plane.hpp), metres. Rover heading θ measured from +x,
/// counter-clockwise; a bearing is the angle of the object from the rover's heading, positive to the left.

#include <cstddef>
#include <vector>

#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// A 2-D vector on the ground plane, metres or m/s.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// Wheel speeds of a differential-drive rover, m/s.
struct WheelSpeeds {
  double left = 0.0;
  double right = 0.0;
};

/// Object follower: forward speed from the range error plus the object's radial speed (the Kalman velocity
/// projected on the line of sight), turn rate from the bearing.
///     v = k_d·(d − d_follow) + v_radial,   ω = k_θ·bearing,   left/right = v ∓ ω·b/2 (then scaled to the limit).
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params follow` prints them).
struct FollowerParams {
  double following_distance_m = 2.0;
  double distance_band_m = 0.5;
  double distance_gain = 1.0;
  double heading_gain = 2.5;
  double wheel_base_m = 0.3;
  double max_wheel_speed_m_s = 1.5;
  bool forward_only = false;

  void visit(FieldVisitor& v) {
    v.field("following_distance_m", following_distance_m,
            {"Following distance d_follow, m, > 0. Typical 1–3.", "m", "> 0"});
    v.field("distance_band_m", distance_band_m,
            {"Half-width of the distance band the follower should stay in, m, > 0. Typical 0.3–1.", "m", "> 0"});
    v.field("distance_gain", distance_gain, {"Range gain k_d, 1/s, > 0. Typical 0.5–2.", "1/s", "> 0"});
    v.field("heading_gain", heading_gain, {"Heading gain k_θ, 1/s, > 0. Typical 1–4.", "1/s", "> 0"});
    v.field("wheel_base_m", wheel_base_m, {"Distance between the wheels b, m, > 0. Typical 0.2–0.6.", "m", "> 0"});
    v.field("max_wheel_speed_m_s", max_wheel_speed_m_s,
            {"Largest wheel speed magnitude, m/s, > 0. Typical 0.5–2. Both wheels are scaled together so the turn "
             "radius is kept when a wheel saturates.",
             "m/s", "> 0"});
    v.field("forward_only", forward_only,
            {"No reversing: the forward speed is clamped at ≥ 0 (true) or may go negative (false).", "", ""});
  }
  /// Throws `Error` naming the field (prefixed "follow."), its value and the rule.
  void validate() const;
};

/// Wheel speeds toward an object at `bearing_rad` and `distance_m`, moving away at `radial_speed_m_s`.
WheelSpeeds follow_command(const FollowerParams& params, double bearing_rad, double distance_m,
                           double radial_speed_m_s);

/// Velocity-obstacle avoidance (Fiorini & Shiller 1998): among sampled velocities |v| ≤ max_speed, the one closest
/// to the preferred velocity whose relative velocity to the obstacle does not bring the two discs closer than
/// `robot_radius_m + obstacle_radius + safety_margin_m` within `time_horizon_s`.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params avoid` prints them).
struct AvoidParams {
  double robot_radius_m = 0.3;
  double safety_margin_m = 0.2;
  double time_horizon_s = 6.0;
  double max_speed_m_s = 1.0;
  int speed_samples = 8;
  int heading_samples = 72;
  double heading_gain = 3.0;
  double wheel_base_m = 0.3;
  double max_wheel_speed_m_s = 1.5;

  void visit(FieldVisitor& v) {
    v.field("robot_radius_m", robot_radius_m, {"Rover radius, m, > 0.", "m", "> 0"});
    v.field("safety_margin_m", safety_margin_m, {"Extra clearance, m, ≥ 0. Typical 0.1–0.3.", "m", ">= 0"});
    v.field("time_horizon_s", time_horizon_s,
            {"Look-ahead time of the velocity obstacle, s, > 0. Typical 3–10.", "s", "> 0"});
    v.field("max_speed_m_s", max_speed_m_s, {"Largest speed, m/s, > 0.", "m/s", "> 0"});
    v.field("speed_samples", speed_samples,
            {"Number of speed samples in (0, max_speed], ≥ 1. Typical 5–10.", "", ">= 1"});
    v.field("heading_samples", heading_samples,
            {"Number of heading samples over the full circle, ≥ 4. Typical 36–72.", "", ">= 4"});
    v.field("heading_gain", heading_gain,
            {"Turn-rate gain k_θ of the differential drive steering toward the chosen velocity (`drive_command`), 1/s, "
             "> 0. Typical 2–5.",
             "1/s", "> 0"});
    v.field("wheel_base_m", wheel_base_m, {"Distance between the wheels b, m, > 0. Typical 0.2–0.6.", "m", "> 0"});
    v.field("max_wheel_speed_m_s", max_wheel_speed_m_s,
            {"Largest wheel speed magnitude, m/s, ≥ max_speed_m_s. Typical 1–2.", "m/s", ">= avoid.max_speed_m_s"});
  }
  /// Throws `Error` naming the field (prefixed "avoid."), its value and the rule.
  void validate() const;
};

/// True when velocity `v` of a rover at `robot` collides within `horizon_s` with a disc of radius `radius` at
/// `obstacle` moving at `obstacle_velocity`: min over t in [0, horizon] of |(robot − obstacle) + (v − v_o)·t| < radius.
bool in_velocity_obstacle(Vec2 v, Vec2 robot, Vec2 obstacle, Vec2 obstacle_velocity, double radius, double horizon_s);

/// The admissible velocity closest to `preferred`: `preferred` itself when it is admissible, else the closest
/// admissible sample (speeds × headings, plus zero). When no sample is admissible the rover stops (zero velocity).
/// The combined radius is robot_radius_m + obstacle_radius_m + safety_margin_m.
Vec2 avoid_velocity(const AvoidParams& params, Vec2 preferred, Vec2 robot, Vec2 obstacle, Vec2 obstacle_velocity,
                    double obstacle_radius_m);

/// Wheel speeds of a differential-drive rover with heading `heading_rad` (from +x, counter-clockwise) steering
/// toward the ground velocity `velocity` (m/s): with e the heading error wrapped to (−π, π],
///     v = |velocity|·max(cos e, 0),   ω = k_θ·e,   left/right = v ∓ ω·b/2 (both scaled together to the limit),
/// with k_θ, b and the limit from `params` (heading_gain, wheel_base_m, max_wheel_speed_m_s). Zero velocity: stop.
WheelSpeeds drive_command(const AvoidParams& params, Vec2 velocity, double heading_rad);

}  // namespace tmtrack
