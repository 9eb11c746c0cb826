#include "tmtrack/servo/rover.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tmtrack {
namespace {

double norm(Vec2 v) { return std::hypot(v.x, v.y); }
Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }

}  // namespace

void FollowerParams::validate() const {
  require(std::isfinite(following_distance_m) && following_distance_m > 0.0, "follow.following_distance_m",
          following_distance_m, "> 0");
  require(std::isfinite(distance_band_m) && distance_band_m > 0.0, "follow.distance_band_m", distance_band_m, "> 0");
  require(std::isfinite(distance_gain) && distance_gain > 0.0, "follow.distance_gain", distance_gain, "> 0");
  require(std::isfinite(heading_gain) && heading_gain > 0.0, "follow.heading_gain", heading_gain, "> 0");
  require(std::isfinite(wheel_base_m) && wheel_base_m > 0.0, "follow.wheel_base_m", wheel_base_m, "> 0");
  require(std::isfinite(max_wheel_speed_m_s) && max_wheel_speed_m_s > 0.0, "follow.max_wheel_speed_m_s",
          max_wheel_speed_m_s, "> 0");
}

void AvoidParams::validate() const {
  require(std::isfinite(robot_radius_m) && robot_radius_m > 0.0, "avoid.robot_radius_m", robot_radius_m, "> 0");
  require(std::isfinite(safety_margin_m) && safety_margin_m >= 0.0, "avoid.safety_margin_m", safety_margin_m, ">= 0");
  require(std::isfinite(time_horizon_s) && time_horizon_s > 0.0, "avoid.time_horizon_s", time_horizon_s, "> 0");
  require(std::isfinite(max_speed_m_s) && max_speed_m_s > 0.0, "avoid.max_speed_m_s", max_speed_m_s, "> 0");
  require(speed_samples >= 1, "avoid.speed_samples", speed_samples, ">= 1");
  require(heading_samples >= 4, "avoid.heading_samples", heading_samples, ">= 4");
  require(std::isfinite(heading_gain) && heading_gain > 0.0, "avoid.heading_gain", heading_gain, "> 0");
  require(std::isfinite(wheel_base_m) && wheel_base_m > 0.0, "avoid.wheel_base_m", wheel_base_m, "> 0");
  require(std::isfinite(max_wheel_speed_m_s) && max_wheel_speed_m_s >= max_speed_m_s, "avoid.max_wheel_speed_m_s",
          max_wheel_speed_m_s, ">= avoid.max_speed_m_s");
}

WheelSpeeds follow_command(const FollowerParams& params, double bearing_rad, double distance_m,
                           double radial_speed_m_s) {
  params.validate();
  double v = params.distance_gain * (distance_m - params.following_distance_m) + radial_speed_m_s;
  if (params.forward_only) v = std::max(v, 0.0);
  const double omega = params.heading_gain * bearing_rad;
  WheelSpeeds w{v - omega * params.wheel_base_m / 2.0, v + omega * params.wheel_base_m / 2.0};
  const double largest = std::max(std::abs(w.left), std::abs(w.right));
  if (largest > params.max_wheel_speed_m_s) {
    const double k = params.max_wheel_speed_m_s / largest;
    w.left *= k;
    w.right *= k;
  }
  return w;
}

bool in_velocity_obstacle(Vec2 v, Vec2 robot, Vec2 obstacle, Vec2 obstacle_velocity, double radius,
                          double horizon_s) {
  const Vec2 q = sub(robot, obstacle);
  const Vec2 w = sub(v, obstacle_velocity);
  const double ww = w.x * w.x + w.y * w.y;
  const double t = ww > 0.0 ? std::clamp(-(q.x * w.x + q.y * w.y) / ww, 0.0, horizon_s) : 0.0;
  return norm({q.x + w.x * t, q.y + w.y * t}) < radius;
}

Vec2 avoid_velocity(const AvoidParams& params, Vec2 preferred, Vec2 robot, Vec2 obstacle, Vec2 obstacle_velocity,
                    double obstacle_radius_m) {
  params.validate();
  const double radius = params.robot_radius_m + obstacle_radius_m + params.safety_margin_m;
  const auto admissible = [&](Vec2 v) {
    return !in_velocity_obstacle(v, robot, obstacle, obstacle_velocity, radius, params.time_horizon_s);
  };
  if (norm(preferred) <= params.max_speed_m_s && admissible(preferred)) return preferred;
  Vec2 best{0.0, 0.0};
  double best_cost = admissible(best) ? norm(preferred) : std::numeric_limits<double>::infinity();
  for (int i = 1; i <= params.speed_samples; ++i) {
    const double speed = params.max_speed_m_s * i / params.speed_samples;
    for (int j = 0; j < params.heading_samples; ++j) {
      const double heading = 2.0 * std::numbers::pi * j / params.heading_samples;
      const Vec2 v{speed * std::cos(heading), speed * std::sin(heading)};
      const double cost = norm(sub(v, preferred));
      if (cost < best_cost && admissible(v)) {
        best = v;
        best_cost = cost;
      }
    }
  }
  return best;
}

WheelSpeeds drive_command(const AvoidParams& params, Vec2 velocity, double heading_rad) {
  params.validate();
  const double speed = norm(velocity);
  if (speed == 0.0) return {};
  double error = std::atan2(velocity.y, velocity.x) - heading_rad;
  error = std::atan2(std::sin(error), std::cos(error));
  const double v = speed * std::max(std::cos(error), 0.0);
  const double omega = params.heading_gain * error;
  WheelSpeeds w{v - omega * params.wheel_base_m / 2.0, v + omega * params.wheel_base_m / 2.0};
  const double largest = std::max(std::abs(w.left), std::abs(w.right));
  if (largest > params.max_wheel_speed_m_s) {
    const double k = params.max_wheel_speed_m_s / largest;
    w.left *= k;
    w.right *= k;
  }
  return w;
}

}  // namespace tmtrack
