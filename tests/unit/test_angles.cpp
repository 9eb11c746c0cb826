#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "tmtrack/camera/angles.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

TEST(BearingCamera, SensorDefaultsAreThePapersCameraAndValidate) {
  EXPECT_NO_THROW(SensorSpec{}.validate());
  const BearingCamera cam = BearingCamera::from_sensor(SensorSpec{});
  EXPECT_NEAR(cam.fx(), 16.0 / (6.35 / 1280.0), 1e-9);  // 3225.2 px
  EXPECT_NEAR(cam.fy(), 16.0 / (4.76 / 960.0), 1e-9);   // 3226.9 px
  EXPECT_DOUBLE_EQ(cam.principal_point().x, 640.0);
  EXPECT_DOUBLE_EQ(cam.principal_point().y, 480.0);
  // The paper quotes a 23.4° FOV for this lens; Eq. (18) at the image edge gives 2·11.22° = 22.4° horizontally.
  EXPECT_NEAR(2.0 * cam.half_fov_x() * kDeg, 22.447, 1e-3);
}

TEST(BearingCamera, HandComputedAnglesEq18) {
  const BearingCamera cam = BearingCamera::from_sensor(SensorSpec{});
  // Right edge, centre row: α = atan(640·(6.35/1280)/16) = atan(0.1984375) = 11.2238°, β = 0.
  const Bearing right = cam.bearing({1280.0, 480.0});
  EXPECT_NEAR(right.alpha * kDeg, 11.22383, 1e-4);
  EXPECT_NEAR(right.beta, 0.0, 1e-12);
  // Bottom edge: β = atan(480·(4.76/960)/16) = atan(0.14875) = 8.4607°.
  EXPECT_NEAR(cam.bearing({640.0, 960.0}).beta * kDeg, 8.46071, 1e-4);
  // Top-left corner: both negative.
  const Bearing tl = cam.bearing({0.0, 0.0});
  EXPECT_NEAR(tl.alpha * kDeg, -11.22383, 1e-4);
  EXPECT_NEAR(tl.beta * kDeg, -8.46071, 1e-4);
  // 100 px right of centre: atan(100·6.35/1280/16) = atan(0.0310059) = 1.77594°.
  EXPECT_NEAR(cam.bearing({740.0, 480.0}).alpha * kDeg, 1.77594, 1e-4);
}

TEST(BearingCamera, PrincipalPointOverride) {
  SensorSpec spec;
  spec.u0 = 600.0;
  spec.v0 = 500.0;
  const BearingCamera cam = BearingCamera::from_sensor(spec);
  const Bearing b = cam.bearing({600.0, 500.0});
  EXPECT_DOUBLE_EQ(b.alpha, 0.0);
  EXPECT_DOUBLE_EQ(b.beta, 0.0);
  EXPECT_NEAR(cam.half_fov_x() * kDeg, std::atan(600.0 / cam.fx()) * kDeg, 1e-12);
}

TEST(BearingCamera, PixelInvertsBearing) {
  const BearingCamera cam = BearingCamera::from_sensor(SensorSpec{});
  const Point p = cam.pixel({0.1, -0.05});
  const Bearing b = cam.bearing(p);
  EXPECT_NEAR(b.alpha, 0.1, 1e-12);
  EXPECT_NEAR(b.beta, -0.05, 1e-12);
}

TEST(BearingCamera, InvalidSensorFieldIsNamed) {
  SensorSpec spec;
  spec.focal_mm = -2.0;
  try {
    (void)BearingCamera::from_sensor(spec);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera.focal_mm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos) << e.what();
  }
}

TEST(BearingCamera, NonFinitePixelGivesNan) {
  const BearingCamera cam = BearingCamera::from_sensor(SensorSpec{});
  EXPECT_TRUE(std::isnan(cam.bearing(kNoPoint).alpha));
}

TEST(BearingCamera, CalibrationFileRoundTripWithDistortion) {
  // Radial distortion k1 = -0.25: a normalised point (0.2, 0.1) has r² = 0.05 and is imaged at
  // (0.2, 0.1)·(1 − 0.25·0.05) = (0.1975, 0.09875), i.e. OpenCV pixel (800·0.1975 + 319.5, 800·0.09875 + 239.5).
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 800.0, 0.0, 319.5, 0.0, 800.0, 239.5, 0.0, 0.0, 1.0);
  const cv::Mat d = (cv::Mat_<double>(1, 5) << -0.25, 0.0, 0.0, 0.0, 0.0);
  const BearingCamera cam = BearingCamera::from_calibration(k, d, {640, 480});
  EXPECT_TRUE(cam.has_distortion());
  EXPECT_DOUBLE_EQ(cam.principal_point().x, 320.0);  // OpenCV 319.5 + 0.5

  const auto dir = std::filesystem::temp_directory_path() / "tmtrack_test_angles";
  std::filesystem::create_directories(dir);
  for (const char* name : {"calib.yaml", "calib.xml"}) {
    const auto path = dir / name;
    cam.save_calibration(path);
    const BearingCamera loaded = BearingCamera::load(path);
    EXPECT_TRUE(loaded.has_distortion());
    EXPECT_EQ(loaded.size(), cv::Size(640, 480));
    const Point distorted{800.0 * 0.1975 + 319.5 + 0.5, 800.0 * 0.09875 + 239.5 + 0.5};
    const Bearing b = loaded.bearing(distorted);
    EXPECT_NEAR(b.alpha, std::atan(0.2), 1e-9) << name;
    EXPECT_NEAR(b.beta, std::atan(0.1), 1e-9) << name;
    // Without undistorting, the angle would be atan(0.1975): 0.14° off.
    EXPECT_GT(std::abs(std::atan(0.1975) - std::atan(0.2)) * kDeg, 0.1);
    const Point back = loaded.pixel(b);
    EXPECT_NEAR(back.x, distorted.x, 1e-6);
    EXPECT_NEAR(back.y, distorted.y, 1e-6);
  }
  std::filesystem::remove_all(dir);
}

TEST(BearingCamera, SensorFileAndMissingKey) {
  const auto dir = std::filesystem::temp_directory_path() / "tmtrack_test_angles_sensor";
  write_file_atomic(dir / "cam.yaml",
                    "%YAML:1.0\nsensor_width_mm: 6.35\nsensor_height_mm: 4.76\nfocal_mm: 16\nwidth: 1280\nheight: 960\n");
  const BearingCamera cam = BearingCamera::load(dir / "cam.yaml");
  EXPECT_NEAR(cam.bearing({1280.0, 480.0}).alpha * kDeg, 11.22383, 1e-4);
  write_file_atomic(dir / "bad.yaml", "%YAML:1.0\nsensor_width_mm: 6.35\nfocal_mm: 16\nwidth: 1280\nheight: 960\n");
  try {
    (void)BearingCamera::load(dir / "bad.yaml");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sensor_height_mm"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack
