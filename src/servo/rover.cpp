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

FollowResult simulate_follow(const FollowerParams& params, double object_speed_m_s, double duration_s,
                             double dt_s) {
  params.validate();
  FollowResult r;
  r.min_distance_m = std::numeric_limits<double>::infinity();
  // The object: straight along +y for 4 m, then a left circle of radius 4 m.
  const double straight = 4.0, turn_radius = 4.0;
  const auto object_at = [&](double t) {
    const double s = object_speed_m_s * t;
    if (s <= straight) return Vec2{0.0, s};
    const double a = (s - straight) / turn_radius;
    return Vec2{-turn_radius + turn_radius * std::cos(a), straight + turn_radius * std::sin(a)};
  };
  Vec2 rover{0.0, -params.following_distance_m};
  double heading = std::numbers::pi / 2.0;
  const auto steps = static_cast<std::size_t>(duration_s / dt_s);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt_s;
    const Vec2 object = object_at(t);
    const Vec2 velocity{(object_at(t + dt_s).x - object.x) / dt_s, (object_at(t + dt_s).y - object.y) / dt_s};
    const Vec2 los = sub(object, rover);
    const double distance = norm(los);
    double bearing = std::atan2(los.y, los.x) - heading;
    bearing = std::atan2(std::sin(bearing), std::cos(bearing));
    const double radial = (velocity.x * los.x + velocity.y * los.y) / distance;
    const WheelSpeeds w = follow_command(params, bearing, distance, radial);
    const double v = (w.left + w.right) / 2.0, omega = (w.right - w.left) / params.wheel_base_m;
    rover.x += v * std::cos(heading) * dt_s;
    rover.y += v * std::sin(heading) * dt_s;
    heading += omega * dt_s;
    ++r.steps;
    if (std::abs(distance - params.following_distance_m) > params.distance_band_m) ++r.distance_band_violations;
    r.min_distance_m = std::min(r.min_distance_m, distance);
    r.max_distance_m = std::max(r.max_distance_m, distance);
  }
  return r;
}

AvoidResult simulate_avoid(const AvoidParams& params, bool avoid, double duration_s, double dt_s) {
  params.validate();
  AvoidResult r;
  r.min_clearance_m = std::numeric_limits<double>::infinity();
  const Vec2 goal{0.0, 10.0};
  const double obstacle_radius = 0.3;
  const Vec2 obstacle_velocity{1.0, 0.0};
  Vec2 rover{0.0, 0.0}, obstacle{-5.0, 5.0};
  const auto steps = static_cast<std::size_t>(duration_s / dt_s);
  for (std::size_t k = 0; k < steps && !r.reached_goal; ++k) {
    const Vec2 to_goal = sub(goal, rover);
    const double d = norm(to_goal);
    const double speed = std::min(params.max_speed_m_s, d / dt_s);
    const Vec2 preferred{to_goal.x / d * speed, to_goal.y / d * speed};
    const Vec2 v = avoid ? avoid_velocity(params, preferred, rover, obstacle, obstacle_velocity, obstacle_radius)
                         : preferred;
    rover.x += v.x * dt_s;
    rover.y += v.y * dt_s;
    obstacle.x += obstacle_velocity.x * dt_s;
    obstacle.y += obstacle_velocity.y * dt_s;
    ++r.steps;
    r.min_clearance_m = std::min(r.min_clearance_m, norm(sub(rover, obstacle)) - params.robot_radius_m - obstacle_radius);
    r.reached_goal = norm(sub(goal, rover)) < 0.2;
  }
  return r;
}

}  // namespace tmtrack
