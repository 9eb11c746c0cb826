// `tmtrack track --camera FILE`: bearing angles (Cai et al. 2015, Eq. (18)) as extra per-frame CSV columns.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  return cells;
}

TEST(CliCamera, TrackAddsAlphaBetaColumns) {
  const fs::path dir = fresh_dir("camera");
  // A 320×240 image of the paper's sensor and lens: dx = 6.35/320 mm, f = 16 mm.
  write_file_atomic(dir / "cam.yaml",
                    "%YAML:1.0\nsensor_width_mm: 6.35\nsensor_height_mm: 4.76\nfocal_mm: 16\nwidth: 320\nheight: 240\n");
  const CliResult r = run_cli("track 'synth:satellite?frames=4&size=320x240' -t tm -q --camera " +
                              (dir / "cam.yaml").string() + " --csv " + (dir / "f.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "f.csv");
  std::string header, row;
  std::getline(in, header);
  EXPECT_NE(header.find(",template_updated,error,alpha_deg,beta_deg"), std::string::npos) << header;
  int rows = 0;
  while (std::getline(in, row)) {
    const auto cells = split(row);
    ASSERT_EQ(cells.size(), 24u) << row;
    const double cx = std::stod(cells[6]), cy = std::stod(cells[7]);
    const double alpha = std::atan((cx - 160.0) * (6.35 / 320.0) / 16.0) * 180.0 / std::numbers::pi;
    const double beta = std::atan((cy - 120.0) * (4.76 / 240.0) / 16.0) * 180.0 / std::numbers::pi;
    EXPECT_NEAR(std::stod(cells[22]), alpha, 1e-3) << row;
    EXPECT_NEAR(std::stod(cells[23]), beta, 1e-3) << row;
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  fs::remove_all(dir);
}

TEST(CliCamera, PlainYamlLikeConfigIsAccepted) {
  const fs::path dir = fresh_dir("camera_plain");
  // No `%YAML:1.0` line, comments, and a YAML 1.2 directive in the second file: read like `--config`.
  write_file_atomic(dir / "cam.yaml", "# the paper's sensor at 320x240\nsensor_width_mm: 6.35\nsensor_height_mm: 4.76\n"
                                      "focal_mm: 16\nwidth: 320\nheight: 240\n");
  write_file_atomic(dir / "cam12.yaml", "%YAML 1.2\n---\nsensor_width_mm: 6.35\nsensor_height_mm: 4.76\n"
                                        "focal_mm: 16\nwidth: 320\nheight: 240\n");
  for (const char* file : {"cam.yaml", "cam12.yaml"}) {
    const CliResult r = run_cli("track 'synth:satellite?frames=2&size=320x240' -t tm -q --camera " +
                                (dir / file).string() + " --csv " + (dir / "f.csv").string());
    ASSERT_EQ(r.exit_code, 0) << file << ": " << r.output;
    std::ifstream in(dir / "f.csv");
    std::string header;
    std::getline(in, header);
    EXPECT_NE(header.find(",alpha_deg,beta_deg"), std::string::npos) << header;
  }
  fs::remove_all(dir);
}

TEST(CliCamera, CameraOfAnotherImageSizeIsFlagged) {
  const fs::path dir = fresh_dir("camera_size");
  write_file_atomic(dir / "cam.yaml", "sensor_width_mm: 6.35\nsensor_height_mm: 4.76\nfocal_mm: 16\nwidth: 320\n"
                                      "height: 240\n");
  const std::string camera = (dir / "cam.yaml").string();
  // Frames of 640x480 against a camera of 320x240: a warning naming both sizes, and a field in the JSON.
  const CliResult other = run_cli("track 'synth:satellite?frames=3&size=640x480' -t tm -q --camera " + camera +
                                  " --csv " + (dir / "f.csv").string() + " --json " + (dir / "s.json").string());
  ASSERT_EQ(other.exit_code, 0) << other.output;
  EXPECT_NE(other.output.find("[warning] --camera '" + camera + "' describes 320x240 images, the frames are 640x480"),
            std::string::npos)
      << other.output;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "s.json"));
  ASSERT_TRUE(j.contains("camera")) << j.dump(2);
  EXPECT_EQ(j["camera"]["size_matches_frames"], false);
  EXPECT_EQ(j["camera"]["width"], 320);
  EXPECT_EQ(j["camera"]["height"], 240);
  // The camera's own size: no warning, and the JSON says it matches.
  const CliResult same = run_cli("track 'synth:satellite?frames=3&size=320x240' -t tm -q --camera " + camera +
                                 " --csv " + (dir / "f.csv").string() + " --json " + (dir / "s.json").string());
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_EQ(same.output.find("describes"), std::string::npos) << same.output;
  j = nlohmann::json::parse(std::ifstream(dir / "s.json"));
  EXPECT_EQ(j["camera"]["size_matches_frames"], true);
  fs::remove_all(dir);
}

TEST(CliCamera, UnparsableCameraFileSaysWhatIsExpected) {
  const fs::path dir = fresh_dir("camera_garbage");
  write_file_atomic(dir / "cam.yaml", "focal_mm: [16\nwidth: {320\n");
  const CliResult r = run_cli("track 'synth:satellite?frames=2&size=320x240' -t tm -q --camera " +
                              (dir / "cam.yaml").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: " + (dir / "cam.yaml").string() + ": not a camera file: expected YAML"),
            std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

TEST(CliCamera, BadCameraFileNamesTheKey) {
  const fs::path dir = fresh_dir("camera_bad");
  write_file_atomic(dir / "cam.yaml", "%YAML:1.0\nsensor_width_mm: 6.35\nwidth: 320\nheight: 240\n");
  const CliResult r = run_cli("track 'synth:satellite?frames=2&size=320x240' -t tm -q --camera " +
                              (dir / "cam.yaml").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("sensor_height_mm"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack::test
