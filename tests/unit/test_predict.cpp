#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tmtrack/core/error.hpp"
#include "tmtrack/predict/least_squares.hpp"

namespace tmtrack {
namespace {

// A non-polynomial history, so a wrong weight cannot hide behind an exact fit.
const std::vector<double> kHistory = {3.7, -1.25, 8.5, 2.0, 11.125, 6.5, -4.0};

TEST(LeastSquaresExtrapolate, ThreePointLineIsThePapersClosedForm) {
  for (std::size_t k = 2; k < kHistory.size(); ++k) {
    const std::vector<double> t = {static_cast<double>(k - 2), static_cast<double>(k - 1), static_cast<double>(k)};
    const std::vector<double> x = {kHistory[k - 2], kHistory[k - 1], kHistory[k]};
    const double closed = (4.0 * kHistory[k] + kHistory[k - 1] - 2.0 * kHistory[k - 2]) / 3.0;
    EXPECT_NEAR(least_squares_extrapolate(t, x, 1, static_cast<double>(k + 1)), closed, 1e-9);
  }
}

TEST(LeastSquaresExtrapolate, FivePointParabolaIsThePapersClosedForm) {
  for (std::size_t k = 4; k < kHistory.size(); ++k) {
    std::vector<double> t, x;
    for (std::size_t i = k - 4; i <= k; ++i) {
      t.push_back(100.0 + static_cast<double>(i));  // any origin: only differences matter
      x.push_back(kHistory[i]);
    }
    const double closed =
        (9.0 * kHistory[k] - 4.0 * kHistory[k - 2] - 3.0 * kHistory[k - 3] + 3.0 * kHistory[k - 4]) / 5.0;
    EXPECT_NEAR(least_squares_extrapolate(t, x, 2, 100.0 + static_cast<double>(k + 1)), closed, 1e-9);
  }
}

TEST(LeastSquaresExtrapolate, DegreeZeroIsTheMean) {
  const std::vector<double> t = {0, 1, 2, 3};
  const std::vector<double> x = {1, 2, 4, 9};
  EXPECT_NEAR(least_squares_extrapolate(t, x, 0, 10.0), 4.0, 1e-12);
}

TEST(LeastSquaresExtrapolate, ContractViolationsThrow) {
  const std::vector<double> t = {0, 1}, x = {1, 2}, x3 = {1, 2, 3}, same = {2, 2, 2};
  EXPECT_THROW(least_squares_extrapolate(t, x3, 1, 2.0), Error);    // lengths differ
  EXPECT_THROW(least_squares_extrapolate(t, x, 2, 2.0), Error);     // too few samples
  EXPECT_THROW(least_squares_extrapolate(t, x, 3, 2.0), Error);     // unsupported degree
  EXPECT_THROW(least_squares_extrapolate(same, x3, 1, 3.0), Error);  // times do not determine a line
}

TEST(LeastSquaresPredictor, DefaultsValidateAndBadValuesAreNamed) {
  EXPECT_NO_THROW(PredictorParams{}.validate());
  PredictorParams p;
  p.linear_weight = 1.5;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("linear_weight"), std::string::npos);
  }
  p = {};
  p.quadratic_points = 2;
  EXPECT_THROW(p.validate(), Error);
  p = {};
  p.linear_points = 1;
  EXPECT_THROW(LeastSquaresPredictor{p}, Error);
}

TEST(LeastSquaresPredictor, IntegratedPredictionIsEquation15) {
  LeastSquaresPredictor predictor;
  for (int k = 0; k < 5; ++k) predictor.add(k, {kHistory[k], 2.0 * kHistory[k]});
  const double xl = (4.0 * kHistory[4] + kHistory[3] - 2.0 * kHistory[2]) / 3.0;
  const double xq = (9.0 * kHistory[4] - 4.0 * kHistory[2] - 3.0 * kHistory[1] + 3.0 * kHistory[0]) / 5.0;
  const Point p = predictor.predict(5);
  EXPECT_NEAR(p.x, 0.8 * xl + 0.2 * xq, 1e-9);
  EXPECT_NEAR(p.y, 2.0 * (0.8 * xl + 0.2 * xq), 1e-9);
  EXPECT_NEAR(predictor.predict_linear(5).x, xl, 1e-9);
  EXPECT_NEAR(predictor.predict_quadratic(5).x, xq, 1e-9);
}

TEST(LeastSquaresPredictor, LastIsTheLastPositionAddedAndNoneAfterAReset) {
  LeastSquaresPredictor predictor;
  EXPECT_TRUE(std::isnan(predictor.last().x));
  for (int t = 0; t < 12; ++t) predictor.add(t, {1.0 + t, 2.0 - 0.5 * t});  // more than the predictor keeps
  EXPECT_EQ(predictor.last().x, 12.0);
  EXPECT_EQ(predictor.last().y, -3.5);
  predictor.reset();
  EXPECT_TRUE(std::isnan(predictor.last().x));
}

TEST(LeastSquaresPredictor, UniformMotionIsPredictedExactly) {
  LeastSquaresPredictor predictor;
  for (int k = 0; k < 12; ++k) {
    const Point expected{10.0 + 2.5 * k, -3.0 - 1.75 * k};
    if (k >= 2) {  // from two samples on, a line through them is exact
      const Point p = predictor.predict(k);
      EXPECT_NEAR(p.x, expected.x, 1e-9) << "frame " << k;
      EXPECT_NEAR(p.y, expected.y, 1e-9) << "frame " << k;
    }
    predictor.add(k, expected);
  }
}

TEST(LeastSquaresPredictor, UniformAccelerationIsPredictedExactlyByTheQuadraticPart) {
  // x = x0 + v t + a t²/2: the parabola is exact; the integrated value is off by W4 times the line's lag.
  LeastSquaresPredictor predictor;
  const auto x = [](double t) { return 4.0 + 1.5 * t + 0.3 * t * t; };
  for (int k = 0; k < 10; ++k) predictor.add(k, {x(k), -x(k)});
  EXPECT_NEAR(predictor.predict_quadratic(10).x, x(10), 1e-9);
  EXPECT_NEAR(predictor.predict_quadratic(10).y, -x(10), 1e-9);
  // The 3-point line lags a parabola c·t² by c·(100 − (4·81 + 64 − 2·49)/3) = 10c/3, here 1.0.
  const double line = (4.0 * x(9) + x(8) - 2.0 * x(7)) / 3.0;
  EXPECT_NEAR(predictor.predict_linear(10).x, line, 1e-9);
  EXPECT_NEAR(x(10) - line, 10.0 * 0.3 / 3.0, 1e-9);
  EXPECT_NEAR(predictor.predict(10).x, x(10) - 0.8 * 1.0, 1e-9);
  // A predictor with W4 = 0 follows the acceleration exactly.
  LeastSquaresPredictor quadratic_only({3, 5, 0.0});
  for (int k = 0; k < 10; ++k) quadratic_only.add(k, {x(k), 0.0});
  EXPECT_NEAR(quadratic_only.predict(10).x, x(10), 1e-9);
}

TEST(LeastSquaresPredictor, CopesWithFewerSamplesThanPoints) {
  LeastSquaresPredictor predictor;
  EXPECT_FALSE(is_finite(predictor.predict(0)));  // nothing yet
  predictor.add(0, {5.0, 7.0});
  EXPECT_DOUBLE_EQ(predictor.predict(1).x, 5.0);  // one sample: stay there
  EXPECT_DOUBLE_EQ(predictor.predict(1).y, 7.0);
  predictor.add(1, {6.0, 9.0});
  EXPECT_NEAR(predictor.predict(2).x, 7.0, 1e-12);  // two: the line through both (both parts)
  EXPECT_NEAR(predictor.predict(2).y, 11.0, 1e-12);
  predictor.add(2, {8.0, 9.0});
  // Three: the 3-point line and a parabola through three points (exact interpolation).
  const double xl = (4.0 * 8.0 + 6.0 - 2.0 * 5.0) / 3.0;
  const double xq = 8.0 + (8.0 - 6.0) + ((8.0 - 6.0) - (6.0 - 5.0));  // second differences: 11
  EXPECT_NEAR(predictor.predict(3).x, 0.8 * xl + 0.2 * xq, 1e-9);
  predictor.add(3, {9.0, 9.0});
  EXPECT_EQ(predictor.size(), 4u);
  for (int k = 4; k < 9; ++k) predictor.add(k, {9.0 + k, 9.0});
  EXPECT_EQ(predictor.size(), 5u);  // keeps max(N_linear, N_quadratic)
  predictor.reset();
  EXPECT_TRUE(predictor.empty());
}

TEST(LeastSquaresPredictor, GapsInTimeAreFitted) {
  // Frames 0, 1, 2, then lost until 10, 11: a line in t, not in the sample index.
  LeastSquaresPredictor predictor({3, 5, 1.0});
  for (int k : {0, 1, 2, 10, 11}) predictor.add(k, {2.0 * k, 0.0});
  EXPECT_NEAR(predictor.predict(12).x, 24.0, 1e-9);
}

TEST(LeastSquaresPredictor, RejectsNonIncreasingTimesAndNonFinitePositions) {
  LeastSquaresPredictor predictor;
  predictor.add(3, {1.0, 1.0});
  EXPECT_THROW(predictor.add(3, {1.0, 1.0}), Error);
  EXPECT_THROW(predictor.add(2, {1.0, 1.0}), Error);
  EXPECT_THROW(predictor.add(4, kNoPoint), Error);
}

}  // namespace
}  // namespace tmtrack
