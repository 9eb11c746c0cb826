#include "tmtrack/predict/kalman.hpp"

#include <cmath>

#include "tmtrack/core/error.hpp"

namespace tmtrack {

void KalmanParams::validate() const {
  require(std::isfinite(process_noise) && process_noise > 0.0, "kalman.process_noise", process_noise, "> 0");
  require(std::isfinite(measurement_noise) && measurement_noise > 0.0, "kalman.measurement_noise", measurement_noise,
          "> 0");
  require(std::isfinite(initial_velocity_std) && initial_velocity_std > 0.0, "kalman.initial_velocity_std",
          initial_velocity_std, "> 0");
}

namespace {

// One frame as the time step.
const cv::Matx44d kTransition(1, 0, 1, 0,  //
                              0, 1, 0, 1,  //
                              0, 0, 1, 0,  //
                              0, 0, 0, 1);
const cv::Matx<double, 2, 4> kObservation(1, 0, 0, 0,  //
                                          0, 1, 0, 0);

/// Q of the discrete white-noise-acceleration model for dt = 1: q² [1/4 1/2; 1/2 1] per axis.
cv::Matx44d process_covariance(double q) {
  const double q2 = q * q;
  return cv::Matx44d(q2 / 4, 0, q2 / 2, 0,  //
                     0, q2 / 4, 0, q2 / 2,  //
                     q2 / 2, 0, q2, 0,      //
                     0, q2 / 2, 0, q2);
}

}  // namespace

KalmanFilter::KalmanFilter(const KalmanParams& params) : params_(params) { params_.validate(); }

void KalmanFilter::reset(const Point& position, const Point& velocity) {
  state_ = {position.x, position.y, velocity.x, velocity.y};
  const double p = params_.measurement_noise * params_.measurement_noise;
  const double v = params_.initial_velocity_std * params_.initial_velocity_std;
  covariance_ = cv::Matx44d::diag({p, p, v, v});
  initialised_ = true;
}

Point KalmanFilter::predict() {
  if (!initialised_) throw Error("KalmanFilter::predict: call reset() first");
  state_ = kTransition * state_;
  covariance_ = kTransition * covariance_ * kTransition.t() + process_covariance(params_.process_noise);
  return position();
}

Point KalmanFilter::correct(const Point& z) {
  if (!initialised_) throw Error("KalmanFilter::correct: call reset() first");
  if (!is_finite(z)) throw Error("KalmanFilter::correct: the measurement must be finite");
  const double r2 = params_.measurement_noise * params_.measurement_noise;
  const cv::Matx22d s = kObservation * covariance_ * kObservation.t() + cv::Matx22d(r2, 0, 0, r2);
  const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);  // > 0: S is symmetric positive definite
  const cv::Matx22d s_inv(s(1, 1) / det, -s(0, 1) / det, -s(1, 0) / det, s(0, 0) / det);
  const cv::Matx<double, 4, 2> gain = covariance_ * kObservation.t() * s_inv;
  const cv::Vec2d innovation(z.x - state_(0), z.y - state_(1));
  state_ += gain * innovation;
  // Joseph form keeps P symmetric positive definite.
  const cv::Matx44d i_kh = cv::Matx44d::eye() - gain * kObservation;
  covariance_ = i_kh * covariance_ * i_kh.t() + gain * cv::Matx22d(r2, 0, 0, r2) * gain.t();
  return position();
}

void KalmanFilter::set_velocity(const Point& velocity) {
  if (!initialised_) throw Error("KalmanFilter::set_velocity: call reset() first");
  state_(2) = velocity.x;
  state_(3) = velocity.y;
  const double v = params_.initial_velocity_std * params_.initial_velocity_std;
  for (int i = 0; i < 4; ++i) {
    covariance_(2, i) = covariance_(i, 2) = 0.0;
    covariance_(3, i) = covariance_(i, 3) = 0.0;
  }
  covariance_(2, 2) = covariance_(3, 3) = v;
}

}  // namespace tmtrack
