#include "tmtrack/servo/pd_controller.hpp"

#include <algorithm>
#include <cmath>

namespace tmtrack {

void PdParams::validate() const {
  require(std::isfinite(kp) && kp >= 0.0, "pd.kp", kp, ">= 0");
  require(std::isfinite(kd) && kd >= 0.0, "pd.kd", kd, ">= 0");
  require(std::isfinite(dead_zone_rad) && dead_zone_rad >= 0.0, "pd.dead_zone_rad", dead_zone_rad, ">= 0");
  require(std::isfinite(derivative_time_constant_s) && derivative_time_constant_s >= 0.0,
          "pd.derivative_time_constant_s", derivative_time_constant_s, ">= 0");
  require(std::isfinite(max_force_n) && max_force_n > 0.0, "pd.max_force_n", max_force_n, "> 0");
  require(std::isfinite(sample_time_s) && sample_time_s > 0.0, "pd.sample_time_s", sample_time_s, "> 0");
}

PdController::PdController(const PdParams& params) : params_(params) { params_.validate(); }

void PdController::reset() {
  has_previous_ = false;
  derivative_ = 0.0;
}

double PdController::update(double angle_rad) {
  double force = 0.0;
  if (!std::isfinite(angle_rad)) {
    reset();
  } else {
    const double tau = params_.derivative_time_constant_s;
    const double t = params_.sample_time_s;
    const double difference = has_previous_ ? angle_rad - previous_angle_ : 0.0;
    derivative_ = (tau * derivative_ + params_.kd * difference) / (tau + t);
    previous_angle_ = angle_rad;
    has_previous_ = true;
    if (std::abs(angle_rad) >= params_.dead_zone_rad) {
      force = std::clamp(-(params_.kp * angle_rad + derivative_), -params_.max_force_n, params_.max_force_n);
    }
  }
  const int sign = (force > 0.0) - (force < 0.0);
  if (sign != 0) {
    ++active_steps_;
    impulse_n_s_ += std::abs(force) * params_.sample_time_s;
    if (sign != previous_sign_) ++firings_;
  }
  previous_sign_ = sign;
  return force;
}

}  // namespace tmtrack
