#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/predict/kalman.hpp"

namespace tmtrack {
namespace {

TEST(KalmanFilter, DefaultsValidate) { EXPECT_NO_THROW(KalmanParams{}.validate()); }

TEST(KalmanFilter, InvalidFieldIsNamed) {
  KalmanParams p;
  p.measurement_noise = 0.0;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("kalman.measurement_noise"), std::string::npos) << e.what();
  }
}

TEST(KalmanFilter, PredictBeforeResetThrows) {
  KalmanFilter f;
  EXPECT_THROW(f.predict(), Error);
  EXPECT_THROW(f.correct({1.0, 2.0}), Error);
}

TEST(KalmanFilter, PredictMovesByVelocity) {
  KalmanFilter f;
  f.reset({10.0, 20.0}, {3.0, -2.0});
  const Point p = f.predict();
  EXPECT_DOUBLE_EQ(p.x, 13.0);
  EXPECT_DOUBLE_EQ(p.y, 18.0);
  // P grows by Q: position variance r² + v₀² + q²/4 for the default noise model.
  const KalmanParams d;
  EXPECT_NEAR(f.covariance()(0, 0),
              d.measurement_noise * d.measurement_noise + d.initial_velocity_std * d.initial_velocity_std +
                  d.process_noise * d.process_noise / 4.0,
              1e-12);
}

TEST(KalmanFilter, UniformMotionConvergesWithNoisyMeasurements) {
  // x = 10 + 3k, y = 200 − 1.5k, measured with σ = 2 px Gaussian noise; the filter starts at rest. The process
  // noise is set low, as it should be for an object known to move uniformly.
  KalmanParams p;
  p.process_noise = 0.05;
  KalmanFilter f(p);
  cv::RNG rng(42);
  f.reset({10.0, 200.0});
  double worst_late_position_error = 0.0;
  for (int k = 1; k <= 60; ++k) {
    f.predict();
    const Point truth{10.0 + 3.0 * k, 200.0 - 1.5 * k};
    f.correct({truth.x + rng.gaussian(2.0), truth.y + rng.gaussian(2.0)});
    if (k > 30) worst_late_position_error = std::max(worst_late_position_error, distance(f.position(), truth));
  }
  EXPECT_NEAR(f.velocity().x, 3.0, 0.25);
  EXPECT_NEAR(f.velocity().y, -1.5, 0.25);
  EXPECT_LT(worst_late_position_error, 2.5);  // below the 2√2 ≈ 2.8 px of a raw measurement's expected error
}

TEST(KalmanFilter, NoiselessUniformMotionGivesExactVelocity) {
  KalmanFilter f;
  f.reset({0.0, 0.0});
  for (int k = 1; k <= 40; ++k) {
    f.predict();
    f.correct({2.0 * k, 0.5 * k});
  }
  EXPECT_NEAR(f.velocity().x, 2.0, 1e-3);
  EXPECT_NEAR(f.velocity().y, 0.5, 1e-3);
  const Point next = f.predict();
  EXPECT_NEAR(next.x, 82.0, 1e-2);
  EXPECT_NEAR(next.y, 20.5, 1e-2);
}

TEST(KalmanFilter, CovarianceStaysSymmetric) {
  KalmanFilter f;
  f.reset({5.0, 5.0});
  for (int k = 0; k < 100; ++k) {
    f.predict();
    f.correct({5.0 + k, 5.0});
  }
  const cv::Matx44d& p = f.covariance();
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(p(i, i), 0.0);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(p(i, j), p(j, i), 1e-9);
  }
}

TEST(KalmanFilter, SetVelocityStopsDrift) {
  KalmanFilter f;
  f.reset({0.0, 0.0}, {4.0, 4.0});
  f.set_velocity({0.0, 0.0});
  const Point p = f.predict();
  EXPECT_DOUBLE_EQ(p.x, 0.0);
  EXPECT_DOUBLE_EQ(p.y, 0.0);
}

}  // namespace
}  // namespace tmtrack
