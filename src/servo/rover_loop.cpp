#include "tmtrack/servo/rover_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include "sim/random.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/predict/kalman.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGoalReachedM = 0.2;       // avoid: the goal is reached within this distance
constexpr double kVisibleCounted = 0.5;     // frames_visible counts frames with at least this visible fraction
constexpr double kPathSampleS = 0.25;       // nominal paths are sampled this often for the clutter keep-out
// The clutter keeps off the routes over this horizon (or the whole run, when longer), so the scene of a seed does
// not depend on the run's duration: a shorter run sees the first part of the same scene.
constexpr double kLayoutHorizonS = 60.0;
constexpr double kLayoutMarginM = 4.0;      // clutter lies within this of the paths' bounding box
constexpr double kCrateSpacingM = 0.8;      // least distance between two clutter crates
constexpr double kDiscMinRadiusM = 0.08;
constexpr double kDiscMaxRadiusM = 0.30;
constexpr std::uint64_t kLayoutIndex = 1;   // index of the rover's streams (the fixed scene uses index 0)

double norm(Vec2 v) { return std::hypot(v.x, v.y); }
Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

std::string text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

struct Motion {
  Vec2 position;
  Vec2 velocity;
};

// The object at time t: follow — straight along +y from `following_distance_m` ahead of the rover, then a left
// circle; avoid — a straight line at constant velocity.
Motion object_at(RoverBehaviour behaviour, const RoverLoopParams& p, double t) {
  if (behaviour == RoverBehaviour::avoid) {
    return {{p.obstacle_start_x_m + p.obstacle_velocity_x_m_s * t, p.obstacle_start_y_m + p.obstacle_velocity_y_m_s * t},
            {p.obstacle_velocity_x_m_s, p.obstacle_velocity_y_m_s}};
  }
  const double y0 = p.follow.following_distance_m;
  const double s = p.object_speed_m_s * t;
  if (s <= p.straight_m) return {{0.0, y0 + s}, {0.0, p.object_speed_m_s}};
  const double a = (s - p.straight_m) / p.turn_radius_m;
  const double r = p.turn_radius_m;
  return {{-r + r * std::cos(a), y0 + p.straight_m + r * std::sin(a)},
          {-p.object_speed_m_s * std::sin(a), p.object_speed_m_s * std::cos(a)}};
}

// Points along the object's path and the rover's nominal one (follow: the object's path from the rover's start;
// avoid: the straight line to the goal), for keeping clutter crates off the routes.
std::vector<Vec2> nominal_paths(RoverBehaviour behaviour, const RoverLoopParams& p) {
  std::vector<Vec2> points;
  const double horizon = std::max(p.duration_s, kLayoutHorizonS);
  for (double t = 0.0; t <= horizon; t += kPathSampleS) points.push_back(object_at(behaviour, p, t).position);
  const Vec2 end = behaviour == RoverBehaviour::avoid ? Vec2{p.goal_x_m, p.goal_y_m} : points.front();
  const int n = static_cast<int>(std::ceil(norm(end) / kPathSampleS));
  for (int i = 0; i <= n; ++i) points.push_back({end.x * i / std::max(n, 1), end.y * i / std::max(n, 1)});
  return points;
}

// Clutter crates beside the routes and discs around them, from the seed.
GroundLayout rover_layout(RoverBehaviour behaviour, const RoverLoopParams& p) {
  const std::vector<Vec2> path = nominal_paths(behaviour, p);
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;
  for (const Vec2& q : path) {
    x0 = std::min(x0, q.x);
    x1 = std::max(x1, q.x);
    y0 = std::min(y0, q.y);
    y1 = std::max(y1, q.y);
  }
  x0 -= kLayoutMarginM;
  x1 += kLayoutMarginM;
  y0 -= kLayoutMarginM;
  y1 += kLayoutMarginM;
  cv::RNG rng = sim::make_rng(static_cast<std::uint64_t>(p.seed), sim::kClutter, kLayoutIndex);
  GroundLayout layout;
  for (int attempts = 0; static_cast<int>(layout.crates.size()) < p.clutter_box_count && attempts < 10000;
       ++attempts) {
    const Vec2 c{rng.uniform(x0, x1), rng.uniform(y0, y1)};
    const auto near = [&](Vec2 q, double d) { return norm(sub(c, q)) < d; };
    if (std::any_of(path.begin(), path.end(), [&](Vec2 q) { return near(q, p.clutter_clearance_m); })) continue;
    if (std::any_of(layout.crates.begin(), layout.crates.end(),
                    [&](const GroundLayout::Crate& o) { return near({o.x_m, o.y_m}, kCrateSpacingM); })) {
      continue;
    }
    layout.crates.push_back({c.x, c.y, static_cast<int>(layout.crates.size())});
  }
  for (int i = 0; i < p.clutter_disc_count; ++i) {
    GroundLayout::Disc d;
    d.x_m = rng.uniform(x0, x1);
    d.y_m = rng.uniform(y0, y1);
    d.radius_m = rng.uniform(kDiscMinRadiusM, kDiscMaxRadiusM);
    d.bgr = {rng.uniform(30.0, 220.0), rng.uniform(30.0, 220.0), rng.uniform(30.0, 220.0)};
    layout.discs.push_back(d);
  }
  return layout;
}

// A perception strategy: fills a step's measurement and estimate fields from its rover pose and true object.
class Perception {
 public:
  virtual ~Perception() = default;
  /// Returns the rendered image (empty when nothing is rendered).
  virtual cv::Mat observe(RoverStep& step) = 0;
};

class TruthPerception final : public Perception {
 public:
  cv::Mat observe(RoverStep& s) override {
    s.measured = s.object;
    s.estimate = s.object;
    s.estimate_velocity = s.object_velocity;
    s.has_estimate = true;
    s.status = Status::tracking;
    s.visible_fraction = std::numeric_limits<double>::quiet_NaN();
    return {};
  }
};

// The tracker's overrides: for rtm, ground-plane resizing with the rover camera's geometry and template correction
// on a slow score decay (the crate's faces darken as it turns from the sun: docs/servo.md), then the user's. rtm's
// claims from evidence are off: a template re-cut on the slow decay is claimed only while the first template still
// confirms it, and the turned crate's first (front) face no longer does, so the loop, which uses claimed frames
// only, would lose the crate (seed 1: 302 band violations with them, 0 without; docs/rtm.md).
ParamMap tracker_overrides_for(const RoverLoopParams& p, const GroundCamera& camera, const ParamMap& user) {
  ParamMap map;
  if (p.tracker == "rtm") {
    map = {{"resize", "true"},
           {"correction_on_decay", "true"},
           {"claim_evidence", "false"},
           {"camera_height_m", text(camera.height_m)},
           {"camera_tilt_rad", text(camera.tilt_rad)},
           {"focal_px", text(camera.focal_px)},
           {"cx", text(camera.cx)},
           {"cy", text(camera.cy)}};
  }
  for (const auto& [name, value] : user) map[name] = value;
  return map;
}

// The crate turns with its path, its front face (toward −y at yaw 0) turned backwards: yaw = heading − π/2.
double object_yaw(Vec2 velocity) { return std::atan2(velocity.y, velocity.x) - kPi / 2.0; }

class TrackerPerception final : public Perception {
 public:
  TrackerPerception(RoverBehaviour behaviour, const RoverLoopParams& p, const ParamMap& overrides)
      : params_(p),
        size_(p.image_width, p.image_height),
        renderer_(p.scene, size_, static_cast<std::uint64_t>(p.seed), rover_layout(behaviour, p)),
        noise_(sim::make_rng(static_cast<std::uint64_t>(p.seed), sim::kGroundNoise, kLayoutIndex)),
        kalman_(KalmanParams{p.kalman_acceleration_m_s2 * p.dt_s * p.dt_s, p.kalman_measurement_m,
                             p.kalman_initial_velocity_m_s * p.dt_s}),
        tracker_(create_tracker(p.tracker, tracker_overrides_for(p, renderer_.camera(), overrides))) {}

  cv::Mat observe(RoverStep& s) override {
    const GroundView view{s.object.x, s.object.y, object_yaw(s.object_velocity)};
    cv::Mat image = renderer_.render(s.rover, view, noise_);
    s.visible_fraction = renderer_.visible_fraction(s.rover, view);
    if (s.visible_fraction > 0.0) s.true_box = ground_object_box(params_.scene, view, size_, s.rover);
    TrackResult r;
    if (!initialised_) {
      if (!s.true_box) {
        throw Error("rover: the object is not in view in the first frame; check rover.obstacle_start_* and the "
                    "ground.camera_* parameters");
      }
      tracker_->init(image, *s.true_box);
      r.box = s.true_box;
      r.status = Status::tracking;
      r.score = 1.0;
      initialised_ = true;
    } else {
      r = tracker_->update(image);
    }
    s.status = r.status;
    s.score = r.score;
    if (r.box && r.status != Status::lost) s.box = r.box;
    const bool measured = r.box && (r.status == Status::tracking || r.status == Status::reacquired);
    const std::optional<Vec2> z = measured ? ground_position(*r.box, s.rover) : std::nullopt;
    if (kalman_.initialised()) kalman_.predict();
    if (z) {
      s.measured = *z;
      if (kalman_.initialised()) kalman_.correct({z->x, z->y});
      else kalman_.reset({z->x, z->y});
    }
    if (kalman_.initialised()) {
      s.has_estimate = true;
      s.estimate = {kalman_.position().x, kalman_.position().y};
      s.estimate_velocity = {kalman_.velocity().x / params_.dt_s, kalman_.velocity().y / params_.dt_s};
    }
    return image;
  }

 private:
  // The world position of the object whose box is `box`: the ground point under its bottom-centre pixel, pushed
  // back by half the crate's depth along the line of sight. Nothing when that pixel is not below the horizon.
  [[nodiscard]] std::optional<Vec2> ground_position(const Box& box, const GroundPose& pose) const {
    const GroundCamera& camera = renderer_.camera();
    const Point bottom{box.x + box.width / 2.0, box.y + box.height};
    if (!(bottom.y > camera.horizon_row() + 1.0)) return std::nullopt;
    GroundPoint g = camera.ground_point(bottom);
    const double range = std::hypot(g.x, g.y);
    const double push = params_.scene.object_depth_m / 2.0 / range;
    g.x += g.x * push;
    g.y += g.y * push;
    const GroundPoint w = to_world_frame(pose, g);
    return Vec2{w.x, w.y};
  }

  RoverLoopParams params_;
  cv::Size size_;
  GroundRenderer renderer_;
  cv::RNG noise_;
  KalmanFilter kalman_;
  std::unique_ptr<Tracker> tracker_;
  bool initialised_ = false;
};

}  // namespace

template <>
std::span<const std::string_view> enum_names<RoverBehaviour>() {
  static constexpr std::array<std::string_view, 2> names = {"follow", "avoid"};
  return names;
}

template <>
std::span<const std::string_view> enum_names<RoverPerception>() {
  static constexpr std::array<std::string_view, 2> names = {"tracker", "truth"};
  return names;
}

void RoverLoopParams::visit(FieldVisitor& v) {
  v.field("perception", perception, {"Perception strategy. Default `tracker`.", "", "tracker or truth"});
  v.field("tracker", tracker,
          {"Tracker (factory name) for `tracker` perception. Default rtm: for rtm the ground-plane resizing is "
           "switched on with the rover camera's geometry unless the tracker's own section says otherwise.",
           "", ""});
  v.field("dt_s", dt_s,
          {"Control and camera period, s, in [0.01, 1]. Typical 0.05 (20 frames/s).", "s", "in [0.01, 1]"});
  v.field(
      "duration_s", duration_s,
      {"Simulated time, s, in (0, 600]. Follow runs this long; avoid stops earlier at the goal.", "s", "in (0, 600]"});
  v.field("image_width", image_width,
          {"Image size of the rover camera, pixels, each in [64, 4096]. The focal length scales with the width "
           "(`ground_camera`), so every size shows the same view.",
           "px", "in [64, 4096]"});
  v.field("image_height", image_height,
          {"Image size of the rover camera, pixels, each in [64, 4096]. The focal length scales with the width "
           "(`ground_camera`), so every size shows the same view.",
           "px", "in [64, 4096]"});
  v.field("seed", seed, {"Seed of the ground texture, the clutter and the sensor noise, ≥ 0.", "", ">= 0"});
  v.field("clutter_box_count", clutter_box_count,
          {"Static clutter crates placed from the seed beside the routes (≥ `clutter_clearance_m` from the object's "
           "and the rover's nominal paths), [0, 20]. Default 3.",
           "", "in [0, 20]"});
  v.field("clutter_disc_count", clutter_disc_count,
          {"Flat coloured discs on the ground around the routes, [0, 1000]. Default 60: texture that moves in the "
           "image as the rover drives and turns.",
           "", "in [0, 1000]"});
  v.field("clutter_clearance_m", clutter_clearance_m,
          {"Least distance of a clutter crate from the nominal paths, m, ≥ 0. Default 1.5.", "m", "in [0, 100]"});
  v.field("kalman_acceleration_m_s2", kalman_acceleration_m_s2,
          {"Standard deviation of the object's acceleration in the Kalman filter on the ground, m/s², > 0. Default 1.",
           "m/s²", "> 0"});
  v.field("kalman_measurement_m", kalman_measurement_m,
          {"Standard deviation of a measured ground position, m, > 0. Default 0.05 (a pixel row is 1.6 cm of ground at "
           "2 m, 10 cm at 5 m).",
           "m", "> 0"});
  v.field(
      "kalman_initial_velocity_m_s", kalman_initial_velocity_m_s,
      {"Standard deviation of the initial velocity (the filter starts at rest), m/s, > 0. Default 1.", "m/s", "> 0"});
  v.field("object_speed_m_s", object_speed_m_s,
          {"The object's speed, m/s, in (0, 5]. It starts `follow.following_distance_m` ahead of the rover, drives "
           "`straight_m` along +y, then a left circle of radius `turn_radius_m`.",
           "m/s", "in (0, 5]"});
  v.field("straight_m", straight_m, {"m, ≥ 0", "m", "in [0, 1000]"});
  v.field("turn_radius_m", turn_radius_m, {"m, > 0", "m", "in (0, 1000]"});
  v.field("settle_s", settle_s,
          {"Band violations are counted from this time on, s, ≥ 0 (the Kalman velocity starts at rest, so the object "
           "pulls away at first). Default 3.",
           "s", "in [0, 600]"});
  v.field("goal_x_m", goal_x_m,
          {"Goal, world frame, m. The rover drives toward it at `avoid.max_speed_m_s` and stops within 0.2 m.", "m",
           "in [-1000, 1000]"});
  v.field("goal_y_m", goal_y_m,
          {"Goal, world frame, m. The rover drives toward it at `avoid.max_speed_m_s` and stops within 0.2 m.", "m",
           "in [-1000, 1000]"});
  v.field("obstacle_start_x_m", obstacle_start_x_m,
          {"The obstacle's start and constant velocity, m and m/s. The defaults cross the rover's straight route at "
           "(0, 6) at t = 6 s: a collision when driving straight; it is seen 20° left, 8.6 m away, at the start.",
           "m", "in [-1000, 1000]"});
  v.field("obstacle_start_y_m", obstacle_start_y_m,
          {"The obstacle's start and constant velocity, m and m/s. The defaults cross the rover's straight route at "
           "(0, 6) at t = 6 s: a collision when driving straight; it is seen 20° left, 8.6 m away, at the start.",
           "m", "in [-1000, 1000]"});
  v.field("obstacle_velocity_x_m_s", obstacle_velocity_x_m_s,
          {"The obstacle's start and constant velocity, m and m/s. The defaults cross the rover's straight route at "
           "(0, 6) at t = 6 s: a collision when driving straight; it is seen 20° left, 8.6 m away, at the start.",
           "m/s", "in [-1000, 1000]"});
  v.field("obstacle_velocity_y_m_s", obstacle_velocity_y_m_s,
          {"The obstacle's start and constant velocity, m and m/s. The defaults cross the rover's straight route at "
           "(0, 6) at t = 6 s: a collision when driving straight; it is seen 20° left, 8.6 m away, at the start.",
           "m/s", "in [-1000, 1000]"});
  v.field("avoidance", avoidance,
          {"Velocity obstacles on (true) or drive straight to the goal (false: the reference run).", "", ""});
  v.field(
      "stable_after_frames", stable_after_frames,
      {"VO engages after this many consecutive frames with a measurement (`tracking` or `reacquired`), ≥ 1 — Mishra et "
       "al.: \"once the tracker has stabilized\". Before that the rover drives straight. Default 10 (0.5 s).",
       "", ">= 1"});
}

void RoverLoopParams::validate() const {
  const int perception_index = static_cast<int>(perception);
  require(perception_index >= 0 && perception_index < static_cast<int>(enum_names<RoverPerception>().size()),
          "rover.perception", perception_index, "tracker or truth");
  if (tracker.empty()) throw Error("rover.tracker must name a tracker (see `tmtrack trackers`), got an empty name");
  require(in_range(dt_s, 0.01, 1.0), "rover.dt_s", dt_s, "in [0.01, 1]");
  require(in_range(duration_s, 0.0, 600.0) && duration_s > 0.0, "rover.duration_s", duration_s, "in (0, 600]");
  require(image_width >= 64 && image_width <= 4096, "rover.image_width", image_width, "in [64, 4096]");
  require(image_height >= 64 && image_height <= 4096, "rover.image_height", image_height, "in [64, 4096]");
  require(seed >= 0, "rover.seed", seed, ">= 0");
  require(clutter_box_count >= 0 && clutter_box_count <= 20, "rover.clutter_box_count", clutter_box_count,
          "in [0, 20]");
  require(clutter_disc_count >= 0 && clutter_disc_count <= 1000, "rover.clutter_disc_count", clutter_disc_count,
          "in [0, 1000]");
  require(in_range(clutter_clearance_m, 0.0, 100.0), "rover.clutter_clearance_m", clutter_clearance_m,
          "in [0, 100]");
  require(std::isfinite(kalman_acceleration_m_s2) && kalman_acceleration_m_s2 > 0.0,
          "rover.kalman_acceleration_m_s2", kalman_acceleration_m_s2, "> 0");
  require(std::isfinite(kalman_measurement_m) && kalman_measurement_m > 0.0, "rover.kalman_measurement_m",
          kalman_measurement_m, "> 0");
  require(std::isfinite(kalman_initial_velocity_m_s) && kalman_initial_velocity_m_s > 0.0,
          "rover.kalman_initial_velocity_m_s", kalman_initial_velocity_m_s, "> 0");
  require(in_range(object_speed_m_s, 0.0, 5.0) && object_speed_m_s > 0.0, "rover.object_speed_m_s",
          object_speed_m_s, "in (0, 5]");
  require(in_range(straight_m, 0.0, 1000.0), "rover.straight_m", straight_m, "in [0, 1000]");
  require(in_range(turn_radius_m, 0.0, 1000.0) && turn_radius_m > 0.0, "rover.turn_radius_m", turn_radius_m,
          "in (0, 1000]");
  require(in_range(settle_s, 0.0, 600.0), "rover.settle_s", settle_s, "in [0, 600]");
  for (const auto& [name, value] :
       {std::pair{"rover.goal_x_m", goal_x_m}, std::pair{"rover.goal_y_m", goal_y_m},
        std::pair{"rover.obstacle_start_x_m", obstacle_start_x_m},
        std::pair{"rover.obstacle_start_y_m", obstacle_start_y_m},
        std::pair{"rover.obstacle_velocity_x_m_s", obstacle_velocity_x_m_s},
        std::pair{"rover.obstacle_velocity_y_m_s", obstacle_velocity_y_m_s}}) {
    require(in_range(value, -1000.0, 1000.0), name, value, "in [-1000, 1000]");
  }
  require(stable_after_frames >= 1, "rover.stable_after_frames", stable_after_frames, ">= 1");
  follow.validate();
  avoid.validate();
  scene.validate();
}

GroundSceneParams rover_scene_defaults() {
  GroundSceneParams p;
  p.supersampling = 1;
  p.clutter_box_count = 0;
  p.clutter_patch_count = 0;
  return p;
}

RoverLoopResult run_rover_loop(RoverBehaviour behaviour, const RoverLoopParams& params,
                               const ParamMap& tracker_overrides,
                               const std::function<void(const RoverStep&, const cv::Mat&)>& on_step,
                               const std::atomic<bool>* stop) {
  params.validate();
  RoverLoopResult result;
  result.behaviour = behaviour;
  result.perception = params.perception;
  std::unique_ptr<Perception> perception;
  if (params.perception == RoverPerception::truth) {
    perception = std::make_unique<TruthPerception>();
  } else {
    perception = std::make_unique<TrackerPerception>(behaviour, params, tracker_overrides);
    result.tracker = params.tracker;
  }
  const bool follow = behaviour == RoverBehaviour::follow;
  const double wheel_base = follow ? params.follow.wheel_base_m : params.avoid.wheel_base_m;
  result.obstacle_radius_m = std::hypot(params.scene.object_width_m, params.scene.object_depth_m) / 2.0;
  const double radii = params.avoid.robot_radius_m + result.obstacle_radius_m;
  const Vec2 goal{params.goal_x_m, params.goal_y_m};
  const double dt = params.dt_s;
  const auto step_count = static_cast<std::size_t>(std::floor(params.duration_s / dt + 1e-9));

  GroundPose rover{0.0, 0.0, kPi / 2.0};
  int consecutive_measured = 0;
  bool engaged = false;
  result.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < step_count; ++k) {
    RoverStep s;
    s.index = k;
    s.t_s = static_cast<double>(k) * dt;
    s.rover = rover;
    const Motion m = object_at(behaviour, params, s.t_s);
    s.object = m.position;
    s.object_velocity = m.velocity;
    const cv::Mat image = perception->observe(s);
    const bool measured = std::isfinite(s.measured.x);
    consecutive_measured = measured ? consecutive_measured + 1 : 0;

    const Vec2 position{rover.x_m, rover.y_m};
    if (follow) {
      if (s.has_estimate) {
        const Vec2 los = sub(s.estimate, position);
        const double distance = std::max(norm(los), 1e-6);
        const double bearing = wrap(std::atan2(los.y, los.x) - rover.heading_rad);
        const double radial = (s.estimate_velocity.x * los.x + s.estimate_velocity.y * los.y) / distance;
        s.wheels = follow_command(params.follow, bearing, distance, radial);
      }
    } else {
      const Vec2 to_goal = sub(goal, position);
      const double d = norm(to_goal);
      const double speed = std::min(params.avoid.max_speed_m_s, d / dt);
      const Vec2 preferred = d > 0.0 ? Vec2{to_goal.x / d * speed, to_goal.y / d * speed} : Vec2{};
      engaged = engaged || (params.avoidance && consecutive_measured >= params.stable_after_frames);
      s.avoiding = engaged && s.has_estimate;
      const Vec2 v = s.avoiding ? avoid_velocity(params.avoid, preferred, position, s.estimate,
                                                 s.estimate_velocity, result.obstacle_radius_m)
                                : preferred;
      s.wheels = drive_command(params.avoid, v, rover.heading_rad);
      if (s.avoiding && !result.engaged_step) result.engaged_step = k;
    }
    s.speed_m_s = (s.wheels.left + s.wheels.right) / 2.0;
    s.turn_rate_rad_s = (s.wheels.right - s.wheels.left) / wheel_base;
    s.distance_m = norm(sub(s.object, position));
    s.clearance_m = s.distance_m - radii;

    ++result.frames;
    if (measured) ++result.frames_tracked;
    if (s.visible_fraction >= kVisibleCounted) ++result.frames_visible;
    if (s.has_estimate) {
      const double error = norm(sub(s.estimate, s.object));
      result.max_position_error_m = std::max(result.max_position_error_m.value_or(error), error);
    }
    result.min_clearance_m = std::min(result.min_clearance_m, s.clearance_m);
    if (follow) {
      const bool violation =
          std::abs(s.distance_m - params.follow.following_distance_m) > params.follow.distance_band_m;
      if (violation) ++result.distance_band_violations_total;
      if (s.t_s >= params.settle_s - 1e-9) {
        if (violation) ++result.distance_band_violations;
        ++result.settled_steps;
        result.min_distance_m = std::min(result.min_distance_m.value_or(s.distance_m), s.distance_m);
        result.max_distance_m = std::max(result.max_distance_m.value_or(s.distance_m), s.distance_m);
      }
    }
    if (on_step) on_step(s, image);
    result.steps.push_back(std::move(s));

    // Unicycle kinematics, Euler step.
    const RoverStep& done = result.steps.back();
    rover.x_m += done.speed_m_s * std::cos(rover.heading_rad) * dt;
    rover.y_m += done.speed_m_s * std::sin(rover.heading_rad) * dt;
    rover.heading_rad += done.turn_rate_rad_s * dt;
    if (!follow && norm(sub(goal, {rover.x_m, rover.y_m})) < kGoalReachedM) {
      result.reached_goal = true;
      break;
    }
    if (stop && stop->load() && k + 1 < step_count) {
      result.interrupted = true;
      break;
    }
  }
  return result;
}

}  // namespace tmtrack
