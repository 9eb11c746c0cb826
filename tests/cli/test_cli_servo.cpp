// `tmtrack servo` and `tmtrack rover`: outputs and summary keys of the real CLI.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

TEST(CliServo, WritesCsvPlotsAndSummary) {
  const fs::path dir = fresh_dir("servo");
  // 8 m/s: 101 steps from 100 m to 20 m.
  const CliResult r = run_cli("servo -q --out " + (dir / "out").string() + " --json " + (dir / "s.json").string() +
                              " --set servo.approach_speed_m_s=8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "s.json"));
  for (const char* key : {"frames", "frames_target_in_view", "final_lateral_offset_m", "max_abs_alpha_deg",
                          "max_abs_beta_deg", "thruster_firings", "controller"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["frames"], 101);
  EXPECT_EQ(j["controller"], "on");
  EXPECT_EQ(j["frames_target_in_view"], 101);
  for (const char* file : {"servo.csv", "summary.json", "angles.png", "path.png", "forces.png"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  }
  fs::remove_all(dir);
}

// The target starts just outside the view (its template still partly inside) and drifts away: no step has a box
// with the target in view, so there is no bearing error to report: null and "n/a", not 0.
TEST(CliServo, BearingErrorWithNothingMeasuredIsNotAFigure) {
  const fs::path dir = fresh_dir("servo_unmeasured");
  const CliResult r = run_cli("servo --controller off --set servo.initial_offset_y_m=19.9 --set servo.drift_y_m_s=0.5 "
                              "--set servo.approach_speed_m_s=40 --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("max error n/a (no step tracked with the target in view)"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "out" / "summary.json"));
  EXPECT_EQ(j["frames_target_in_view"], 0);
  EXPECT_TRUE(j["max_bearing_error_deg"].is_null()) << j["max_bearing_error_deg"];
  fs::remove_all(dir);
}

TEST(CliServo, BadParameterIsNamed) {
  const CliResult r = run_cli("servo -q --out /tmp --set servo.robot_mass_kg=-1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("servo.robot_mass_kg"), std::string::npos) << r.output;
}

TEST(CliRover, AvoidSummaryHasClearance) {
  const fs::path dir = fresh_dir("rover");
  const CliResult r = run_cli("rover avoid -q --perception truth --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "avoid.json"));
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.1);
  EXPECT_LT(j["straight_min_clearance_m"].get<double>(), 0.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack::test
