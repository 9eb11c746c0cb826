#include "tmtrack/servo/tsr_approach.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;


}  // namespace

void TsrApproachParams::validate() const {
  require(std::isfinite(sensor_width_mm) && sensor_width_mm > 0.0, "servo.sensor_width_mm", sensor_width_mm, "> 0");
  require(std::isfinite(sensor_height_mm) && sensor_height_mm > 0.0, "servo.sensor_height_mm", sensor_height_mm,
          "> 0");
  require(std::isfinite(focal_mm) && focal_mm > 0.0, "servo.focal_mm", focal_mm, "> 0");
  require(image_width >= 32 && image_width <= 4096, "servo.image_width", image_width, "in [32, 4096]");
  require(image_height >= 32 && image_height <= 4096, "servo.image_height", image_height, "in [32, 4096]");
  require(std::isfinite(body_size_m) && body_size_m > 0.0, "servo.body_size_m", body_size_m, "> 0");
  require(std::isfinite(spin_rate_deg_s) && std::abs(spin_rate_deg_s) <= 90.0, "servo.spin_rate_deg_s",
          spin_rate_deg_s, "in [-90, 90]");
  require(std::isfinite(end_range_m) && end_range_m > 0.0, "servo.end_range_m", end_range_m, "> 0");
  require(std::isfinite(start_range_m) && start_range_m > end_range_m, "servo.start_range_m", start_range_m,
          "> servo.end_range_m");
  require(std::isfinite(approach_speed_m_s) && approach_speed_m_s > 0.0, "servo.approach_speed_m_s",
          approach_speed_m_s, "> 0");
  require(std::isfinite(initial_offset_y_m), "servo.initial_offset_y_m", initial_offset_y_m, "finite");
  require(std::isfinite(initial_offset_z_m), "servo.initial_offset_z_m", initial_offset_z_m, "finite");
  require(std::isfinite(drift_y_m_s), "servo.drift_y_m_s", drift_y_m_s, "finite");
  require(std::isfinite(drift_z_m_s), "servo.drift_z_m_s", drift_z_m_s, "finite");
  require(std::isfinite(robot_mass_kg) && robot_mass_kg > 0.0, "servo.robot_mass_kg", robot_mass_kg, "> 0");
  require(std::isfinite(sample_time_s) && sample_time_s > 0.0, "servo.sample_time_s", sample_time_s, "> 0");
  require(seed >= 0, "servo.seed", seed, ">= 0");
  require(std::isfinite(rescale_step) && rescale_step >= 0.0 && rescale_step <= 1.0, "servo.rescale_step",
          rescale_step, "in [0, 1] (0 = never)");
  const double steps = (start_range_m - end_range_m) / (approach_speed_m_s * sample_time_s);
  require(steps <= 1e6, "servo.approach_speed_m_s", approach_speed_m_s,
          "large enough for at most 1e6 steps from start_range_m to end_range_m");
  pd.validate();
  require(pd.sample_time_s == sample_time_s, "pd.sample_time_s", pd.sample_time_s,
          "equal to servo.sample_time_s (" + std::to_string(sample_time_s) + ")");
}

BearingCamera TsrApproachParams::camera() const {
  SensorSpec spec;
  spec.sensor_width_mm = sensor_width_mm;
  spec.sensor_height_mm = sensor_height_mm;
  spec.focal_mm = focal_mm;
  spec.width = image_width;
  spec.height = image_height;
  return BearingCamera::from_sensor(spec);
}

TsrApproachResult run_tsr_approach(const TsrApproachParams& params, const SatelliteSceneParams& scene,
                                   const ParamMap& tracker_overrides,
                                   const std::function<void(const TsrStep&)>& on_step,
                                   const std::atomic<bool>* stop) {
  params.validate();
  scene.validate();
  TsrApproachResult result;
  result.tracker = params.tracker;
  const std::unique_ptr<Tracker> tracker = create_tracker(result.tracker, tracker_overrides);

  const BearingCamera camera = params.camera();
  const cv::Size size{params.image_width, params.image_height};
  const SatelliteRenderer renderer(scene, size, static_cast<std::uint64_t>(params.seed));
  cv::RNG noise(static_cast<std::uint64_t>(params.seed) * 7919u + 1u);
  PdController control_y(params.pd), control_z(params.pd);

  const double t_step = params.sample_time_s;
  const double mass = params.robot_mass_kg;
  const auto frame_count = static_cast<std::size_t>(
      std::floor((params.start_range_m - params.end_range_m) / (params.approach_speed_m_s * t_step) + 1e-9)) + 1;
  double y = params.initial_offset_y_m, z = params.initial_offset_z_m;
  double vy = params.drift_y_m_s, vz = params.drift_z_m_s;
  result.first_frame_out_of_view = frame_count;
  Box template_box;             // the box the tracker was last initialised with
  double template_range = 0.0;  // the range at that moment

  for (std::size_t k = 0; k < frame_count; ++k) {
    TsrStep s;
    s.index = k;
    s.t_s = static_cast<double>(k) * t_step;
    s.range_m = params.start_range_m - params.approach_speed_m_s * s.t_s;
    s.y_m = y;
    s.z_m = z;
    s.vy_m_s = vy;
    s.vz_m_s = vz;
    s.truth = {std::atan2(y, s.range_m), std::atan2(z, s.range_m)};
    s.true_centre = camera.pixel(s.truth);
    s.in_view = s.true_centre.x >= 0.0 && s.true_centre.x < size.width && s.true_centre.y >= 0.0 &&
                s.true_centre.y < size.height;

    // The line of sight points at the capture region (the tracked ROI: the root of a solar-panel span), so the
    // satellite's body is placed such that its ROI centre falls on the true bearing.
    SatelliteView view;
    view.angle_rad = params.spin_rate_deg_s * s.t_s / kDeg;
    view.scale = camera.fx() * params.body_size_m / (s.range_m * scene.body_size_px);
    view.body_centre = s.true_centre;
    const Point roi = satellite_roi_centre(scene, view);
    view.body_centre = {2.0 * s.true_centre.x - roi.x, 2.0 * s.true_centre.y - roi.y};
    const cv::Mat image = renderer.render(view, noise);

    TrackResult tracked;
    if (k == 0) {
      template_box = satellite_roi(scene, view);
      template_range = s.range_m;
      tracker->init(image, template_box);
      tracked.box = template_box;
      tracked.status = Status::tracking;
      tracked.score = 1.0;
    } else {
      tracked = tracker->update(image);
    }
    s.status = tracked.status;
    s.score = tracked.score;
    const bool has_box = tracked.box.has_value() && tracked.status != Status::lost;
    s.measured_centre = has_box ? tracked.centre() : kNoPoint;
    s.measured = camera.bearing(s.measured_centre);
    // Template rescaling from the tether range (see `rescale_step`): re-cut at the tracked centre, scaled box.
    const double growth = template_range / s.range_m;
    if (params.rescale_step > 0.0 && growth - 1.0 >= params.rescale_step && tracked.status == Status::tracking) {
      const Box scaled{0.0, 0.0, template_box.width * growth, template_box.height * growth};
      template_box = scaled.centred_at(s.measured_centre);
      template_range = s.range_m;
      tracker->init(image, template_box);
      s.rescaled = true;
      ++result.rescales;
    }

    if (params.controller) {
      s.force_y_n = control_y.update(s.measured.alpha);
      s.force_z_n = control_z.update(s.measured.beta);
    }

    // Bookkeeping.
    ++result.frames;
    if (s.in_view) ++result.frames_target_in_view;
    else result.first_frame_out_of_view = std::min(result.first_frame_out_of_view, k);
    if (has_box) ++result.frames_tracked;
    result.max_abs_alpha_deg = std::max(result.max_abs_alpha_deg, std::abs(s.truth.alpha) * kDeg);
    result.max_abs_beta_deg = std::max(result.max_abs_beta_deg, std::abs(s.truth.beta) * kDeg);
    if (has_box && s.in_view) {
      const double error =
          std::max(std::abs(s.measured.alpha - s.truth.alpha), std::abs(s.measured.beta - s.truth.beta)) * kDeg;
      result.max_bearing_error_deg = std::max(result.max_bearing_error_deg.value_or(error), error);
    }
    result.final_range_m = s.range_m;
    result.final_lateral_offset_m = std::hypot(y, z);
    result.steps.push_back(s);
    if (on_step) on_step(s);

    // Free-space relative dynamics, zero-order hold on the force (see the header).
    const double ay = s.force_y_n / mass, az = s.force_z_n / mass;
    y += vy * t_step + 0.5 * ay * t_step * t_step;
    z += vz * t_step + 0.5 * az * t_step * t_step;
    vy += ay * t_step;
    vz += az * t_step;
    if (stop && stop->load() && k + 1 < frame_count) {
      result.interrupted = true;
      break;
    }
  }
  result.thruster_firings = control_y.firings() + control_z.firings();
  result.thruster_active_steps = control_y.active_steps() + control_z.active_steps();
  result.impulse_n_s = control_y.impulse_n_s() + control_z.impulse_n_s();
  return result;
}

}  // namespace tmtrack
