#include "tmtrack/predict/least_squares.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

double least_squares_extrapolate(std::span<const double> times, std::span<const double> values, int degree,
                                 double at) {
  if (degree < 0 || degree > 2) {
    throw Error("least_squares_extrapolate: degree must be 0, 1 or 2, got " + std::to_string(degree));
  }
  if (times.size() != values.size()) {
    throw Error("least_squares_extrapolate: " + std::to_string(times.size()) + " times but " +
                std::to_string(values.size()) + " values");
  }
  const auto unknowns = static_cast<std::size_t>(degree + 1);
  if (times.size() < unknowns) {
    throw Error("least_squares_extrapolate: a degree-" + std::to_string(degree) + " fit needs at least " +
                std::to_string(unknowns) + " samples, got " + std::to_string(times.size()));
  }
  // Normal equations in t' = t − t_last (well conditioned for frame indices), solved by Gaussian elimination
  // with partial pivoting: Σ t'^(r+c) a_c = Σ t'^r x (Eq. (12)–(13) for the line, the same for the parabola).
  const double origin = times.back();
  std::array<std::array<double, 4>, 3> m{};
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i] - origin;
    const std::array<double, 5> power = {1.0, t, t * t, t * t * t, t * t * t * t};
    for (std::size_t r = 0; r < unknowns; ++r) {
      for (std::size_t c = 0; c < unknowns; ++c) m[r][c] += power[r + c];
      m[r][3] += power[r] * values[i];
    }
  }
  double scale = 0.0;
  for (std::size_t r = 0; r < unknowns; ++r) scale = std::max(scale, std::abs(m[r][r]));
  for (std::size_t col = 0; col < unknowns; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < unknowns; ++r) {
      if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
    }
    if (!(std::abs(m[pivot][col]) > 1e-12 * scale)) {
      throw Error("least_squares_extrapolate: the sample times do not determine a degree-" + std::to_string(degree) +
                  " fit (repeated times?)");
    }
    std::swap(m[col], m[pivot]);
    for (std::size_t r = 0; r < unknowns; ++r) {
      if (r == col) continue;
      const double f = m[r][col] / m[col][col];
      for (std::size_t c = col; c < 4; ++c) m[r][c] -= f * m[col][c];
    }
  }
  const double t = at - origin;
  double result = 0.0, power = 1.0;
  for (std::size_t c = 0; c < unknowns; ++c) {
    result += m[c][3] / m[c][c] * power;
    power *= t;
  }
  return result;
}

void PredictorParams::validate() const {
  require(linear_points >= 2, "linear_points", linear_points, ">= 2");
  require(quadratic_points >= 3, "quadratic_points", quadratic_points, ">= 3");
  require(linear_weight >= 0.0 && linear_weight <= 1.0, "linear_weight", linear_weight, "in [0, 1]");
}

LeastSquaresPredictor::LeastSquaresPredictor(const PredictorParams& params) : params_(params) { params_.validate(); }

void LeastSquaresPredictor::reset() {
  times_.clear();
  xs_.clear();
  ys_.clear();
}

void LeastSquaresPredictor::add(double time, const Point& position) {
  if (!std::isfinite(time) || !is_finite(position)) {
    throw Error("LeastSquaresPredictor::add: time and position must be finite");
  }
  if (!times_.empty() && !(time > times_.back())) {
    throw Error("LeastSquaresPredictor::add: times must increase, got " + std::to_string(time) + " after " +
                std::to_string(times_.back()));
  }
  times_.push_back(time);
  xs_.push_back(position.x);
  ys_.push_back(position.y);
  const auto keep = static_cast<std::size_t>(std::max(params_.linear_points, params_.quadratic_points));
  while (times_.size() > keep) {
    times_.pop_front();
    xs_.pop_front();
    ys_.pop_front();
  }
}

Point LeastSquaresPredictor::fit(std::size_t points, int degree, double time) const {
  if (times_.empty()) return kNoPoint;
  const std::size_t n = std::min(points, times_.size());
  const int used_degree = std::min(degree, static_cast<int>(n) - 1);  // fewer samples: a lower degree
  const std::vector<double> t(times_.end() - static_cast<std::ptrdiff_t>(n), times_.end());
  const std::vector<double> x(xs_.end() - static_cast<std::ptrdiff_t>(n), xs_.end());
  const std::vector<double> y(ys_.end() - static_cast<std::ptrdiff_t>(n), ys_.end());
  return {least_squares_extrapolate(t, x, used_degree, time), least_squares_extrapolate(t, y, used_degree, time)};
}

Point LeastSquaresPredictor::predict_linear(double time) const {
  return fit(static_cast<std::size_t>(params_.linear_points), 1, time);
}

Point LeastSquaresPredictor::predict_quadratic(double time) const {
  return fit(static_cast<std::size_t>(params_.quadratic_points), 2, time);
}

Point LeastSquaresPredictor::predict(double time) const {
  if (times_.empty()) return kNoPoint;
  const Point l = predict_linear(time);
  const Point q = predict_quadratic(time);
  const double w = params_.linear_weight;
  return {w * l.x + (1.0 - w) * q.x, w * l.y + (1.0 - w) * q.y};
}

}  // namespace tmtrack
