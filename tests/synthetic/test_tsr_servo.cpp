// The closed-loop TSR approach (Cai et al. 2015, Sections 3–4): render → track → Eq. (18) → Eq. (19) → dynamics.
// Runs at 320×240 with a 2 m/s approach (401 steps from 100 m to 20 m) to keep the test short.
#include <gtest/gtest.h>

#include <cmath>

#include "tmtrack/core/error.hpp"
#include "tmtrack/servo/tsr_approach.hpp"

namespace tmtrack {
namespace {

// Without the range re-cut (`servo.rescale_step` = 0, the default since session 13): dtm follows the 5× growth by its
// own scale estimate (issue 15 item 4); docs/servo.md has the loop with and without the re-cut at 1 and 2 m/s.
TsrApproachParams test_params() {
  TsrApproachParams p;
  p.approach_speed_m_s = 2.0;
  return p;
}

TEST(TsrServo, DefaultsValidate) { EXPECT_NO_THROW(TsrApproachParams{}.validate()); }

TEST(TsrServo, SampleTimeMismatchIsNamed) {
  TsrApproachParams p;
  p.pd.sample_time_s = 0.2;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pd.sample_time_s"), std::string::npos) << e.what();
  }
}

TEST(TsrServo, UnknownTrackerThrows) {
  TsrApproachParams p = test_params();
  p.tracker = "nonexistent";
  EXPECT_THROW((void)run_tsr_approach(p, SatelliteSceneParams{}), Error);
}

TEST(TsrServo, ControllerOnKeepsTargetInViewAndClosesTheOffset) {
  const TsrApproachResult r = run_tsr_approach(test_params(), SatelliteSceneParams{});
  ASSERT_EQ(r.frames, 401u);
  EXPECT_NEAR(r.final_range_m, 20.0, 1e-9);
  EXPECT_EQ(r.frames_target_in_view, r.frames);
  EXPECT_EQ(r.frames_tracked, r.frames);
  // Documented bound (docs/servo.md): 1 m at 20 m. The dead zone alone allows 20·tan(0.57°) = 0.2 m per axis;
  // the tracker's bearing error adds the rest: dtm (the default) is within 0.1° of the truth most of the time but
  // briefly off by up to 2.1° on this faster approach (seed 1: a match on the spinning panel's mirror image).
  EXPECT_LT(r.final_lateral_offset_m, 1.0);
  ASSERT_TRUE(r.max_bearing_error_deg);
  EXPECT_LT(*r.max_bearing_error_deg, 2.5);
  // The loop keeps the target near the boresight, well inside the 11.2° × 8.5° half field of view.
  EXPECT_LT(r.max_abs_alpha_deg, 2.0);
  EXPECT_LT(r.max_abs_beta_deg, 2.0);
  EXPECT_GT(r.thruster_firings, 0u);
}

TEST(TsrServo, ControllerOffDriftsOutOfView) {
  TsrApproachParams p = test_params();
  p.controller = false;
  const TsrApproachResult r = run_tsr_approach(p, SatelliteSceneParams{});
  ASSERT_EQ(r.frames, 401u);
  EXPECT_LT(r.frames_target_in_view, r.frames);
  EXPECT_LT(r.first_frame_out_of_view, r.frames);
  EXPECT_EQ(r.thruster_firings, 0u);
  // Free drift: y = 3 + 0.08·40 = 6.2 m, z = −2 − 0.06·40 = −4.4 m at the end.
  EXPECT_NEAR(r.final_lateral_offset_m, std::hypot(6.2, 4.4), 1e-6);
}

TEST(TsrServo, DeadZoneCutsThrusterFirings) {
  TsrApproachParams with = test_params();
  TsrApproachParams without = test_params();
  without.pd.dead_zone_rad = 0.0;
  const TsrApproachResult a = run_tsr_approach(with, SatelliteSceneParams{});
  const TsrApproachResult b = run_tsr_approach(without, SatelliteSceneParams{});
  EXPECT_EQ(a.frames_target_in_view, a.frames);
  EXPECT_EQ(b.frames_target_in_view, b.frames);
  RecordProperty("firings_with_dead_zone", std::to_string(a.thruster_firings));
  RecordProperty("firings_without_dead_zone", std::to_string(b.thruster_firings));
  EXPECT_LT(2 * a.thruster_firings, b.thruster_firings);
  EXPECT_LT(2 * a.thruster_active_steps, b.thruster_active_steps);
  EXPECT_LT(a.impulse_n_s, b.impulse_n_s);
}

}  // namespace
}  // namespace tmtrack
