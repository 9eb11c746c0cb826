#pragma once
/// @file
/// The closed-loop approach of a Tethered Space Robot's Operational Robot to a tumbling non-cooperative satellite,
/// Cai et al. 2015, Sections 3–4 (Figure 4): monocular camera → template tracking → bearing angles (Eq. (18)) →
/// PD control with a dead zone (Eq. (19)) → relative dynamics. Full description and measured numbers: docs/servo.md.
///
/// Relative state: the target's position relative to the robot's camera, in the camera frame — range x along the
/// tether direction (the optical axis), lateral y to the right (image u) and z downwards (image v).
/// - Dynamics: free space (no orbital terms; Clohessy–Wiltshire terms are negligible over a 100 m, 1–3 minute
///   approach at low orbit rates compared with the thruster forces). Per lateral axis a double integrator with the
///   robot's mass, integrated exactly for a force held constant over a sample (zero-order hold):
///     y_{k+1} = y_k + v_k·T + ½·(F_k/m)·T²,   v_{k+1} = v_k + (F_k/m)·T.
///   F is the force of Eq. (19) acting on the relative offset; the robot's thrusters push the robot with −F (the
///   target moves right in the image ⇒ the robot thrusts right).
/// - Range: closes at a constant `approach_speed_m_s` (held by a separate range loop, e.g. the tether reel), from
///   `start_range_m` to `end_range_m`.
/// - Drift: an initial lateral velocity (`drift_*_m_s`), e.g. from an imperfect release; no other disturbance.
/// - Image: the target centre is at the pinhole projection of (y/x, z/x) = (tan α, tan β) through the camera; the
///   satellite's scale is f·body_size_m/(x·body_size_px) (∝ 1/range); it spins in the image plane at
///   `spin_rate_deg_s` (the tumble).

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tmtrack/camera/angles.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/core/track_result.hpp"
#include "tmtrack/servo/pd_controller.hpp"
#include "tmtrack/sim/satellite.hpp"

namespace tmtrack {

/// Parameters of the simulated approach. Lengths in metres, times in seconds, angles in degrees.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params servo` prints them).
struct TsrApproachParams {
  // --- Camera (the paper's sensor and lens at a reduced resolution: same FOV, 22.4° × 16.9°) ---
  double sensor_width_mm = 6.35;
  double sensor_height_mm = 4.76;
  double focal_mm = 16.0;
  int image_width = 320;
  int image_height = 240;

  // --- Target ---
  double body_size_m = 1.6;
  double spin_rate_deg_s = 3.0;

  // --- Approach ---
  double start_range_m = 100.0;
  double end_range_m = 20.0;
  double approach_speed_m_s = 1.0;
  double initial_offset_y_m = 3.0;
  double initial_offset_z_m = -2.0;
  double drift_y_m_s = 0.08;
  double drift_z_m_s = -0.06;
  double robot_mass_kg = 20.0;
  double sample_time_s = 0.1;

  // --- Control ---
  bool controller = true;
  std::string tracker = "dtm";
  double rescale_step = 0.0;
  int seed = 1;
  /// PD parameters of both axes (Eq. (19): Kpα = Kpβ, Kdα = Kdβ, α0 = β0). Not visited here: config section `pd`.
  PdParams pd;

  void visit(FieldVisitor& v) {
    v.field("sensor_width_mm", sensor_width_mm, {"Sensor width, mm, > 0. Paper: 6.35.", "mm", "> 0"});
    v.field("sensor_height_mm", sensor_height_mm, {"Sensor height, mm, > 0. Paper: 4.76.", "mm", "> 0"});
    v.field("focal_mm", focal_mm, {"Focal length, mm, > 0. Paper: 16.", "mm", "> 0"});
    v.field("image_width", image_width,
            {"Image width, pixels, [32, 4096]. Paper 1280; 320 keeps the simulation fast (806 px focal length).", "px",
             "in [32, 4096]"});
    v.field("image_height", image_height, {"Image height, pixels, [32, 4096]. Paper 960.", "px", "in [32, 4096]"});
    v.field(
        "body_size_m", body_size_m,
        {"Side of the satellite's body, metres, > 0. Typical 1–3. 1.6 m gives a 13 px body at 100 m, 64 px at 20 m.",
         "m", "> 0"});
    v.field(
        "spin_rate_deg_s", spin_rate_deg_s,
        {"Tumble: in-plane spin rate of the target as seen by the camera, degrees per second, [−90, 90]. Typical 1–10.",
         "deg/s", "in [-90, 90]"});
    v.field("start_range_m", start_range_m,
            {"Range at the start, metres, > end_range_m. Paper: 100.", "m", "> servo.end_range_m"});
    v.field("end_range_m", end_range_m, {"Range at which the approach ends, metres, > 0. Paper: 20.", "m", "> 0"});
    v.field("approach_speed_m_s", approach_speed_m_s,
            {"Closing speed along the tether direction, m/s, > 0. Typical 0.2–2.", "m/s", "> 0"});
    v.field("initial_offset_y_m", initial_offset_y_m,
            {"Initial lateral offset of the target, to the right, metres, finite. 3 m at 100 m is α = 1.7°.", "m",
             "finite"});
    v.field("initial_offset_z_m", initial_offset_z_m,
            {"Initial vertical offset of the target, downwards, metres, finite.", "m", "finite"});
    v.field("drift_y_m_s", drift_y_m_s,
            {"Initial lateral drift (relative velocity), m/s, finite. Typical 0.02–0.2.", "m/s", "finite"});
    v.field("drift_z_m_s", drift_z_m_s, {"Initial vertical drift, m/s, finite.", "m/s", "finite"});
    v.field("robot_mass_kg", robot_mass_kg, {"Mass of the Operational Robot, kg, > 0. Typical 10–100.", "kg", "> 0"});
    v.field(
        "sample_time_s", sample_time_s,
        {"Control and camera period T, seconds, > 0; must equal `pd.sample_time_s`. Typical 0.04–0.2.", "s", "> 0"});
    v.field("controller", controller, {"Closed loop (true) or free drift with the tracker running (false).", "", ""});
    v.field("tracker", tracker, {"The tracker (factory name). Default dtm, the paper's.", "", ""});
    v.field("rescale_step", rescale_step,
            {"Template rescaling from the tether range: over the approach the target grows 5×, and a template of fixed "
             "size (dtm's, as in the paper) loses it. The range is known in a TSR (the tether's released length), so "
             "each time the apparent size 1/range has grown by this fraction since the last template was cut, and the "
             "tracker is tracking, the tracker is re-initialised at its tracked centre with the box scaled by the "
             "range ratio (the same idea as Mishra et al.'s template resizing from the ground-plane geometry). In [0, "
             "1]; 0 = never (the default since session 13: dtm's own scale estimate follows the growth, with a lower "
             "bearing error at 1 and 2 m/s, docs/servo.md). Typical 0, or 0.05 for a tracker without a scale "
             "estimate.",
             "", "in [0, 1] (0 = never)"});
    v.field("seed", seed, {"Seed of the star field and the sensor noise, ≥ 0.", "", ">= 0"});
  }
  /// Throws `Error` naming the field (prefixed "servo." or "pd."), its value and the rule.
  void validate() const;
  /// The camera these parameters describe.
  [[nodiscard]] BearingCamera camera() const;
};

/// One control step.
struct TsrStep {
  std::size_t index = 0;           ///< 0-based step
  double t_s = 0.0;                ///< time since the start, s
  double range_m = 0.0;            ///< x: range along the tether direction
  double y_m = 0.0;                ///< true lateral offset (right)
  double z_m = 0.0;                ///< true vertical offset (down)
  double vy_m_s = 0.0;             ///< true lateral relative velocity
  double vz_m_s = 0.0;             ///< true vertical relative velocity
  Bearing truth;                   ///< true bearing atan(y/x), atan(z/x), radians
  Bearing measured;                ///< bearing of the tracked box centre (NaN when the tracker reports no box)
  Point true_centre;               ///< where the target centre is in the image, pixels
  Point measured_centre = kNoPoint;  ///< the tracked box centre, pixels
  bool in_view = false;            ///< the true target centre is inside the image
  Status status = Status::lost;    ///< the tracker's status (step 0: `tracking`, the initial box)
  bool rescaled = false;           ///< the template was re-cut at a new size from the range after this step
  double score = 0.0;              ///< the tracker's confidence
  double force_y_n = 0.0;          ///< Eq. (19) force on y (0 with the controller off)
  double force_z_n = 0.0;          ///< Eq. (19) force on z
};

/// The outcome of an approach.
struct TsrApproachResult {
  std::vector<TsrStep> steps;
  std::string tracker;                     ///< the tracker actually used
  std::size_t frames = 0;
  std::size_t frames_target_in_view = 0;
  std::size_t frames_tracked = 0;          ///< steps with a box from the tracker
  std::size_t rescales = 0;                ///< template re-cuts from the range (`rescale_step`)
  /// First step (0-based) at which the target centre was outside the image; equal to `frames` if never.
  std::size_t first_frame_out_of_view = 0;
  double final_range_m = 0.0;
  double final_lateral_offset_m = 0.0;     ///< √(y² + z²) at the last step
  double max_abs_alpha_deg = 0.0;          ///< of the true bearing, over all steps
  double max_abs_beta_deg = 0.0;
  /// Max |measured − true| bearing over steps with a box and the target in view, degrees; none when no step had both.
  std::optional<double> max_bearing_error_deg;
  std::size_t thruster_firings = 0;        ///< both axes (see PdController::firings)
  std::size_t thruster_active_steps = 0;   ///< both axes
  double impulse_n_s = 0.0;                ///< both axes, Σ|F|·T
  bool interrupted = false;                ///< stopped by `stop` before `end_range_m`; the figures cover `steps`
};

/// Runs the approach: render → track → Eq. (18) → Eq. (19) → dynamics, once per sample until the range reaches
/// `end_range_m`. `scene` sets the satellite's appearance (its motion fields are unused). `tracker_overrides` are
/// passed to `create_tracker` (an unknown name throws). `on_step` (optional) sees each step as it completes. When
/// `stop` is set and becomes true (e.g. from a SIGINT handler), the approach ends after the current step.
/// Throws `Error` for invalid parameters.
TsrApproachResult run_tsr_approach(const TsrApproachParams& params, const SatelliteSceneParams& scene,
                                   const ParamMap& tracker_overrides = {},
                                   const std::function<void(const TsrStep&)>& on_step = {},
                                   const std::atomic<bool>* stop = nullptr);

}  // namespace tmtrack
