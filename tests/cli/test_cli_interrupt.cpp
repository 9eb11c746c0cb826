// The interrupt contract (README, exit code 3) of every long-running subcommand: SIGINT mid-run stops the run,
// exit 3, every output closed with a complete line (or frame) for every step done, the JSON says so.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "cli_runner.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

// The frames a video file holds, counted by decoding them (0 when it does not open).
std::size_t decoded_frames(const fs::path& path) {
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) return 0;
  std::size_t n = 0;
  for (cv::Mat frame; capture.read(frame) && !frame.empty();) ++n;
  return n;
}

void expect_interrupted_video_is_complete(const std::string& extension) {
  const fs::path dir = fresh_dir("interrupt_video" + extension);
  const fs::path video = dir / ("v" + extension);
  const CliResult r = interrupt_cli("track 'synth:satellite?frames=100000' -t tm -q --csv " + (dir / "f.csv").string() +
                                        " --json " + (dir / "s.json").string() + " --video " + video.string(),
                                    dir / "f.csv.partial", 20, 0.5, dir);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  const auto csv = lines_of(dir / "f.csv");
  ASSERT_GT(csv.size(), 20u) << r.output;
  const std::size_t frames = csv.size() - 1;  // header
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "s.json"));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_EQ(summary["frames"], frames);
  // The file opens, and every frame the CSV says was processed is in it.
  EXPECT_EQ(decoded_frames(video), frames) << extension;
  fs::remove_all(dir);
}

TEST(CliInterrupt, TrackClosesAnAviVideoWithEveryFrame) { expect_interrupted_video_is_complete(".avi"); }
TEST(CliInterrupt, TrackClosesAnMp4VideoWithEveryFrame) { expect_interrupted_video_is_complete(".mp4"); }

// `csv` holds a header and one complete line (`columns` fields, the first the step index 0, 1, ...) per step done,
// as many as the JSON summary's `frames`, which says `"interrupted": true`.
void expect_complete_steps(const fs::path& csv_path, const fs::path& json_path, std::size_t max_steps) {
  const auto csv = lines_of(csv_path);
  ASSERT_GE(csv.size(), 2u) << csv_path;
  const auto columns = std::count(csv[0].begin(), csv[0].end(), ',');
  for (std::size_t i = 1; i < csv.size(); ++i) {
    EXPECT_EQ(std::count(csv[i].begin(), csv[i].end(), ','), columns) << "line " << i + 1 << ": " << csv[i];
    EXPECT_EQ(csv[i].substr(0, csv[i].find(',')), std::to_string(i - 1)) << "line " << i + 1;
  }
  const auto summary = nlohmann::json::parse(std::ifstream(json_path));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_EQ(summary["frames"], csv.size() - 1);
  EXPECT_LT(csv.size() - 1, max_steps);
  EXPECT_FALSE(fs::exists(csv_path.string() + ".partial"));
}

TEST(CliInterrupt, ServoStopsWithEveryStepDone) {
  const fs::path dir = fresh_dir("interrupt_servo");
  // 0.1 m/s: 8001 steps from 100 m to 20 m, far more than run before the signal.
  const CliResult r = interrupt_cli("servo -q --set servo.approach_speed_m_s=0.1 --out " + (dir / "out").string() +
                                        " --json " + (dir / "s.json").string(),
                                    dir / "out" / "servo.csv.partial", 5, 0.3, dir);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("interrupted after"), std::string::npos) << r.output;
  expect_complete_steps(dir / "out" / "servo.csv", dir / "s.json", 8001);
  expect_complete_steps(dir / "out" / "servo.csv", dir / "out" / "summary.json", 8001);
  fs::remove_all(dir);
}

TEST(CliInterrupt, RoverStopsWithEveryStepDone) {
  const fs::path dir = fresh_dir("interrupt_rover");
  // 400 s at 0.05 s: 8000 rendered and tracked steps.
  const CliResult r = interrupt_cli("rover follow -q --duration 400 --out " + (dir / "out").string() + " --json " +
                                        (dir / "s.json").string() + " --video " + (dir / "v.avi").string(),
                                    dir / "out" / "follow.csv.partial", 5, 0.3, dir);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("interrupted after"), std::string::npos) << r.output;
  expect_complete_steps(dir / "out" / "follow.csv", dir / "s.json", 8000);
  EXPECT_EQ(decoded_frames(dir / "v.avi"), lines_of(dir / "out" / "follow.csv").size() - 1);
  fs::remove_all(dir);
}

/// Sets TMTRACK_TEST_SIGNAL_AT_FRAME (the CLI's test hook: SIGTERM raised once that frame or step is done) for the
/// runs started while it lives: a signal at an exact frame, however loaded the machine.
class SignalAtFrame {
 public:
  explicit SignalAtFrame(std::size_t frame) {
    ::setenv("TMTRACK_TEST_SIGNAL_AT_FRAME", std::to_string(frame).c_str(), 1);
  }
  ~SignalAtFrame() { ::unsetenv("TMTRACK_TEST_SIGNAL_AT_FRAME"); }
  SignalAtFrame(const SignalAtFrame&) = delete;
  SignalAtFrame& operator=(const SignalAtFrame&) = delete;
};

// SIGTERM during the last frame of `track -n N` (a long frame: the run ends after it anyway) used to be lost: exit 0,
// no "interrupted". It ends the run with exit 3, the outputs whole, the JSON saying so.
TEST(CliInterrupt, TrackSignalDuringTheLastFrameExitsThree) {
  const fs::path dir = fresh_dir("interrupt_last_frame");
  const std::string args = "track 'synth:satellite?frames=50&size=320x240' -t tm -q -n 4 --csv " +
                           (dir / "f.csv").string() + " -o " + (dir / "r.txt").string() + " --json " +
                           (dir / "s.json").string();
  for (const std::size_t at : {4u, 2u}) {  // the last frame, and mid-run
    const SignalAtFrame hook(at);
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 3) << at << ": " << r.output;
    EXPECT_NE(r.output.find("interrupted after " + std::to_string(at) + " frames"), std::string::npos) << r.output;
    EXPECT_EQ(lines_of(dir / "f.csv").size(), at + 1) << at;  // header + one line per frame done
    EXPECT_EQ(lines_of(dir / "r.txt").size(), at) << at;
    const auto summary = nlohmann::json::parse(std::ifstream(dir / "s.json"));
    EXPECT_TRUE(summary["interrupted"].get<bool>()) << at;
    EXPECT_EQ(summary["frames"], at);
  }
  fs::remove_all(dir);
}

TEST(CliInterrupt, ServoSignalDuringTheLastStepExitsThree) {
  const fs::path dir = fresh_dir("interrupt_servo_last");
  // 40 m/s: a short approach from 100 m to 20 m (about 21 steps of 0.1 s), counted by a run without the hook.
  const std::string args = "servo -q --set servo.approach_speed_m_s=40 --out " + (dir / "out").string();
  const CliResult full = run_cli(args);
  ASSERT_EQ(full.exit_code, 0) << full.output;
  const std::size_t steps = nlohmann::json::parse(std::ifstream(dir / "out" / "summary.json"))["frames"];
  ASSERT_GE(steps, 2u);
  const SignalAtFrame hook(steps);
  const CliResult r = run_cli(args);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("interrupted after " + std::to_string(steps) + " steps"), std::string::npos) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "out" / "summary.json"));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_EQ(summary["frames"], steps);
  EXPECT_EQ(lines_of(dir / "out" / "servo.csv").size(), steps + 1);
  fs::remove_all(dir);
}

TEST(CliInterrupt, RoverSignalDuringTheLastStepExitsThree) {
  const fs::path dir = fresh_dir("interrupt_rover_last");
  // 1 s at 0.05 s: 20 steps.
  const SignalAtFrame hook(20);
  const CliResult r = run_cli("rover follow -q --perception truth --duration 1 --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("interrupted after 20 steps"), std::string::npos) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "out" / "follow.json"));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_EQ(summary["frames"], 20);
  EXPECT_EQ(lines_of(dir / "out" / "follow.csv").size(), 21u);
  fs::remove_all(dir);
}

TEST(CliInterrupt, DetectSignalDuringAFrameStopsAtTheNextBoundary) {
  const fs::path dir = fresh_dir("interrupt_detect");
  const SignalAtFrame hook(3);
  const CliResult r = run_cli("detect 'synth:satellite?frames=20&size=320x240' -o " + (dir / "d.csv").string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("interrupted after 3 frames"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "d.csv")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "d.csv.partial")) << r.output;
  fs::remove_all(dir);
}

// synth had no handler: a signal killed it mid-folder, images without their ground truth. It stops after the
// current frame with a folder that is a sequence of its own, the truth files covering exactly the frames written.
TEST(CliInterrupt, SynthStopsWithTheTruthOfEveryFrameWritten) {
  const fs::path dir = fresh_dir("interrupt_synth");
  for (const std::size_t at : {3u, 6u}) {  // mid-run, and the last frame
    const SignalAtFrame hook(at);
    const CliResult r = run_cli("synth satellite " + (dir / "seq").string() + " --frames 6 --size 160x120");
    EXPECT_EQ(r.exit_code, 3) << at << ": " << r.output;
    EXPECT_NE(r.output.find("interrupted after " + std::to_string(at) + " frames"), std::string::npos) << r.output;
    EXPECT_EQ(lines_of(dir / "seq" / "groundtruth_rect.txt").size(), at) << at;
    EXPECT_EQ(lines_of(dir / "seq" / "truth.csv").size(), at + 1) << at;
    std::size_t images = 0;
    for (const auto& e : fs::directory_iterator(dir / "seq" / "img")) images += e.path().extension() == ".jpg";
    EXPECT_EQ(images, at) << at;
    const auto scene = nlohmann::json::parse(std::ifstream(dir / "seq" / "scene.json"));
    EXPECT_EQ(scene["frames"], at);
    EXPECT_TRUE(scene["interrupted"].get<bool>());
    fs::remove_all(dir / "seq");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack::test
