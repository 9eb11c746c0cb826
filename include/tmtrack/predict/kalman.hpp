#pragma once
/// @file
/// A constant-velocity Kalman filter for a point in the image: the predictor of `rtm` (Mishra et al. 2013,
/// Section II: "a Kalman filter based approach is used to predict the object's position … a linear discrete time
/// model"). The paper gives no model details; this is the textbook discrete white-noise-acceleration model
/// (Bar-Shalom, Li & Kirubarajan 2001, Section 6.3.2) with one frame as the time step.
///
/// State s = (x, y, vx, vy) in pixels and pixels per frame; measurement z = (x, y).
///     s(k+1) = F s(k) + w,   F = [I  I; 0  I],   w ~ N(0, Q),  Q = q² [I/4  I/2; I/2  I]
///     z(k)   = H s(k) + v,   H = [I  0],         v ~ N(0, R),  R = r² I
/// where q is the standard deviation of the acceleration per frame (`process_noise`) and r the standard deviation
/// of a position measurement (`measurement_noise`).

#include <opencv2/core/matx.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// Noise model of `KalmanFilter`. The defaults suit template matching on 320×240 to 1280×960 video of objects
/// that change speed smoothly.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack trackers rtm` prints them as `kalman_*`).
struct KalmanParams {
  double process_noise = 1.0;
  double measurement_noise = 2.0;
  double initial_velocity_std = 10.0;

  void visit(FieldVisitor& v) {
    v.field("process_noise", process_noise,
            {"Standard deviation of the object's acceleration, pixels/frame², > 0. Larger follows manoeuvres faster "
             "but smooths less. Typical: 0.5–3; default 1.",
             "px/frame²", "> 0"});
    v.field("measurement_noise", measurement_noise,
            {"Standard deviation of a measured position, pixels, > 0. Integer-pixel template matching: about 1–3; "
             "default 2.",
             "px", "> 0"});
    v.field("initial_velocity_std", initial_velocity_std,
            {"Standard deviation of the initial velocity (the filter starts at rest), pixels/frame, > 0. Default 10: "
             "the first measurements set the velocity.",
             "px/frame", "> 0"});
  }
  /// Throws `Error` naming the field (`kalman.<field>`) when a value is not finite and positive.
  void validate() const;
};

/// Constant-velocity Kalman filter in the image plane. Call `reset` once, then per frame `predict` and (when a
/// measurement was accepted) `correct`.
class KalmanFilter {
 public:
  /// Validates `params` (throws `Error`).
  explicit KalmanFilter(const KalmanParams& params = {});

  /// Starts at `position` with `velocity`; the position variance is measurement_noise², the velocity variance
  /// initial_velocity_std².
  void reset(const Point& position, const Point& velocity = {0.0, 0.0});
  /// Time update by one frame: s ← F s, P ← F P Fᵀ + Q. Returns the predicted position. Throws `Error` before
  /// `reset`.
  Point predict();
  /// Measurement update with the measured position `z`: K = P Hᵀ (H P Hᵀ + R)⁻¹, s ← s + K (z − H s),
  /// P ← (I − K H) P (Joseph form). Returns the corrected position. Throws `Error` before `reset` or for a
  /// non-finite `z`.
  Point correct(const Point& z);
  /// Sets the velocity to `velocity` and its variance back to initial_velocity_std² (used when a track is lost and
  /// should stop drifting).
  void set_velocity(const Point& velocity);

  [[nodiscard]] bool initialised() const { return initialised_; }
  [[nodiscard]] Point position() const { return {state_(0), state_(1)}; }
  [[nodiscard]] Point velocity() const { return {state_(2), state_(3)}; }
  /// The state (x, y, vx, vy).
  [[nodiscard]] const cv::Vec4d& state() const { return state_; }
  /// The state covariance P.
  [[nodiscard]] const cv::Matx44d& covariance() const { return covariance_; }
  [[nodiscard]] const KalmanParams& params() const { return params_; }

 private:
  KalmanParams params_;
  cv::Vec4d state_{0.0, 0.0, 0.0, 0.0};
  cv::Matx44d covariance_ = cv::Matx44d::eye();
  bool initialised_ = false;
};

}  // namespace tmtrack
