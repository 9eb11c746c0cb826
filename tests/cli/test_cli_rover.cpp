// `tmtrack rover`: the options of the closed loops, their outputs, and bad input.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

TEST(CliRover, TruthPerceptionWritesCsvPlotsAndSummary) {
  const fs::path dir = fresh_dir("rover_truth");
  const CliResult r = run_cli("rover follow -q --perception truth --duration 5 --out " + (dir / "out").string() +
                              " --json " + (dir / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "s.json"));
  for (const char* key : {"behaviour", "perception", "tracker", "frames", "frames_tracked",
                          "distance_band_violations", "params"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["perception"], "truth");
  EXPECT_EQ(j["frames"], 100);
  EXPECT_EQ(j["distance_band_violations"], 0);
  std::ifstream csv(dir / "out" / "follow.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("step,t_s,rover_x_m,rover_y_m,rover_heading_rad,object_x_m", 0), 0u) << header;
  for (const char* file : {"follow.csv", "follow.json", "follow_paths.png", "follow_distance.png"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  }
  fs::remove_all(dir);
}

// Interrupted before settle_s (3 s): nothing was measured after it, so the figures over those steps are null and
// "n/a", not the inf–0.000 m and 0.0 of an empty range.
TEST(CliRover, FollowInterruptedBeforeSettlingHasNoDistanceFigures) {
  const fs::path dir = fresh_dir("rover_early");
  ::setenv("TMTRACK_TEST_SIGNAL_AT_FRAME", "10", 1);  // the CLI's test hook: SIGTERM once step 10 (t = 0.45 s) is done
  const CliResult r = run_cli("rover follow --perception truth --out " + (dir / "out").string());
  ::unsetenv("TMTRACK_TEST_SIGNAL_AT_FRAME");
  ASSERT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("distance n/a (no step reached it) after 3 s, n/a band violations (0 over the whole run)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("inf"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "out" / "follow.json"));
  EXPECT_EQ(j["frames"], 10);
  EXPECT_EQ(j["settled_steps"], 0);
  EXPECT_TRUE(j["min_distance_m"].is_null()) << j["min_distance_m"];
  EXPECT_TRUE(j["max_distance_m"].is_null()) << j["max_distance_m"];
  EXPECT_TRUE(j["distance_band_violations"].is_null()) << j["distance_band_violations"];
  EXPECT_EQ(j["distance_band_violations_total"], 0);
  EXPECT_EQ(j["max_position_error_m"], 0.0);  // truth perception: an estimate every step, exact
  fs::remove_all(dir);
}

TEST(CliRover, UnknownPerceptionIsAUsageError) {
  const CliResult r = run_cli("rover follow --perception magic --out /tmp");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--perception"), std::string::npos) << r.output;
}

TEST(CliRover, VideoNeedsTrackerPerception) {
  const fs::path dir = fresh_dir("rover_video");
  const CliResult r = run_cli("rover avoid -q --perception truth --out " + dir.string() + " --video " +
                              (dir / "v.avi").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--video needs --perception tracker"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(CliRover, UnsupportedVideoExtensionIsNamed) {
  const fs::path dir = fresh_dir("rover_gif");
  const CliResult r = run_cli("rover avoid -q --out " + dir.string() + " --video " + (dir / "v.gif").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("v.gif"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(CliRover, BadLoopParameterIsNamed) {
  const CliResult r = run_cli("rover follow -q --out /tmp --set rover.stable_after_frames=0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("rover.stable_after_frames"), std::string::npos) << r.output;
}

TEST(CliRover, UnknownLoopParameterIsNamed) {
  const CliResult r = run_cli("rover avoid -q --out /tmp --set rover.no_such_field=1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("rover.no_such_field"), std::string::npos) << r.output;
}

TEST(CliRover, UnknownTrackerIsNamed) {
  const CliResult r = run_cli("rover avoid -q --out /tmp --tracker nosuch");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("nosuch"), std::string::npos) << r.output;
}

TEST(CliRover, NegativeSeedIsAUsageError) {
  const CliResult r = run_cli("rover avoid -q --out /tmp --seed -1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace tmtrack::test
