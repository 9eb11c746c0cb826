#pragma once
/// @file
/// The least-squares integrated predictor of Cai et al. 2015, Section 2.3, Eq. (9)–(15).
///
/// Each coordinate is fitted separately over the last N samples (t_i, x_i) by least squares, with a line
/// X_l(t) = a0 + a1·t (Eq. (9)–(13), N = 3 by default) and with a parabola X_q(t) = a0 + a1·t + a2·t² (Eq. (14),
/// N = 5 by default), both extrapolated to the next time and combined as X = W4·X_l + (1 − W4)·X_q (Eq. (15),
/// W4 = 0.8). With consecutive times the defaults are exactly the paper's closed forms
///     X_l(k+1) = (4x(k) + x(k−1) − 2x(k−2)) / 3,
///     X_q(k+1) = (9x(k) − 4x(k−2) − 3x(k−3) + 3x(k−4)) / 5.
/// Times need not be consecutive: frames skipped while the target was lost simply leave a gap in t.
/// With fewer samples than N a fit uses what there is: a parabola needs 3 samples, a line 2; with fewer the fit
/// degrades to the next lower degree (one sample: the prediction is that sample).

#include <cstddef>
#include <deque>
#include <span>

#include "tmtrack/core/box.hpp"

namespace tmtrack {

/// The value at `at` of the least-squares polynomial of degree `degree` (0, 1 or 2) through the samples
/// (`times[i]`, `values[i]`). Throws `Error` when the spans differ in length, have fewer than degree + 1 samples,
/// or the times do not determine the fit (repeated times).
double least_squares_extrapolate(std::span<const double> times, std::span<const double> values, int degree,
                                 double at);

/// Parameters of the integrated predictor (Cai et al. 2015, Eq. (15)).
struct PredictorParams {
  /// N of the linear fit (Eq. (9)–(13)), samples, ≥ 2. The paper: 3.
  int linear_points = 3;
  /// N of the quadratic fit (Eq. (14)), samples, ≥ 3. The paper: 5.
  int quadratic_points = 5;
  /// W4 of Eq. (15): weight of the linear prediction, in [0, 1]. The paper: 0.8.
  double linear_weight = 0.8;

  /// Throws `Error` naming the field when a value is out of range.
  void validate() const;
};

/// Predicts the next position of a point from its recent history (Cai et al. 2015, Eq. (15)).
class LeastSquaresPredictor {
 public:
  /// Throws `Error` for invalid `params`.
  explicit LeastSquaresPredictor(const PredictorParams& params = {});

  /// Forgets every sample.
  void reset();
  /// Adds the position observed at `time` (e.g. the frame index). Times must increase strictly; a finite position
  /// is required. Throws `Error` otherwise. Only the last max(N_linear, N_quadratic) samples are kept.
  void add(double time, const Point& position);
  /// Number of samples held.
  [[nodiscard]] std::size_t size() const { return times_.size(); }
  [[nodiscard]] bool empty() const { return times_.empty(); }

  /// W4·X_l(time) + (1 − W4)·X_q(time), or `kNoPoint` without samples.
  [[nodiscard]] Point predict(double time) const;
  /// The linear part X_l(time) alone (Eq. (9)–(13)), or `kNoPoint` without samples.
  [[nodiscard]] Point predict_linear(double time) const;
  /// The quadratic part X_q(time) alone (Eq. (14)), or `kNoPoint` without samples.
  [[nodiscard]] Point predict_quadratic(double time) const;
  /// The last position added, or `kNoPoint` without samples.
  [[nodiscard]] Point last() const { return xs_.empty() ? kNoPoint : Point{xs_.back(), ys_.back()}; }

  [[nodiscard]] const PredictorParams& params() const { return params_; }

 private:
  [[nodiscard]] Point fit(std::size_t points, int degree, double time) const;

  PredictorParams params_;
  std::deque<double> times_;
  std::deque<double> xs_;
  std::deque<double> ys_;
};

}  // namespace tmtrack
