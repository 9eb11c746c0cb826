#include <gtest/gtest.h>

#include <cmath>

#include "tmtrack/camera/ground_plane.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

TEST(GroundCamera, DefaultsValidate) { EXPECT_NO_THROW(GroundCamera{}.validate()); }

TEST(GroundCamera, InvalidFieldIsNamed) {
  GroundCamera cam;
  cam.height_m = -1.0;
  try {
    cam.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ground_camera.height_m"), std::string::npos);
  }
}

TEST(GroundCamera, HorizonRowUntilted) {
  GroundCamera cam;
  cam.tilt_rad = 0.0;
  EXPECT_DOUBLE_EQ(cam.horizon_row(), cam.cy);
}

TEST(GroundCamera, HandComputedProjection) {
  // h = 1, tilt = 0, f = 100, principal point (50, 50): a ground point 10 m ahead lies f·h/Y = 10 px below cy.
  GroundCamera cam{1.0, 0.0, 100.0, 50.0, 50.0};
  const Point p = cam.project({2.0, 10.0, 0.0});
  EXPECT_NEAR(p.x, 50.0 + 100.0 * 2.0 / 10.0, 1e-12);
  EXPECT_NEAR(p.y, 60.0, 1e-12);
}

TEST(GroundCamera, GroundPointInvertsProjection) {
  GroundCamera cam{0.8, 0.3, 600.0, 320.0, 240.0};
  for (double y : {2.0, 5.0, 17.0}) {
    for (double x : {-1.5, 0.0, 2.0}) {
      const GroundPoint g = cam.ground_point(cam.project({x, y, 0.0}));
      EXPECT_NEAR(g.x, x, 1e-9);
      EXPECT_NEAR(g.y, y, 1e-9);
    }
  }
}

TEST(GroundCamera, ImageSizeIsProportionalToDistanceBelowHorizon) {
  GroundCamera cam{0.8, 0.25, 600.0, 320.0, 240.0};
  // A 0.4 m wide object standing on the ground at two distances: its image width ratio equals the row ratio.
  auto width_at = [&](double y) {
    return cam.project({0.2, y, 0.0}).x - cam.project({-0.2, y, 0.0}).x;
  };
  const double row_near = cam.project({0.0, 3.0, 0.0}).y;
  const double row_far = cam.project({0.0, 9.0, 0.0}).y;
  EXPECT_NEAR(width_at(9.0) / width_at(3.0), cam.scale_between_rows(row_near, row_far), 1e-12);
  EXPECT_NEAR(cam.depth_at_row(row_far), cam.depth({0.0, 9.0, 0.0}), 1e-9);
}

}  // namespace
}  // namespace tmtrack
