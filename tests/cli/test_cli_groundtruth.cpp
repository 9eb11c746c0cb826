// `tmtrack track SOURCE --groundtruth FILE`: a video or an image folder scored like an OTB folder, from an OTB box
// file read by the same parser; a bad file is a one-line error naming the file and the line.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli_runner.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/sequence.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

constexpr int kFrames = 40;

/// An AUC as the summary prints it (three decimals).
std::string fmt_auc(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

class CliGroundTruth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fresh_dir("groundtruth");
    // A lossless OTB folder written by `tmtrack synth`, and a lossless (FFV1) video of the very same frames.
    const CliResult synth = run_cli("synth satellite " + (dir_ / "otb").string() + " --frames " +
                                    std::to_string(kFrames) + " --size 320x240 --seed 3 --format png");
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    const std::vector<fs::path> frames = list_images(dir_ / "otb" / "img");
    ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
    cv::VideoWriter writer((dir_ / "frames.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'),
                           25.0, {320, 240}, true);
    ASSERT_TRUE(writer.isOpened()) << "no FFV1 encoder in the installed FFmpeg";
    for (const fs::path& f : frames) writer.write(cv::imread(f.string(), cv::IMREAD_COLOR));
    writer.release();
    // The video decodes to the same pixels, so any difference below is the scoring's, not the input's.
    cv::VideoCapture capture((dir_ / "frames.avi").string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(capture.isOpened());
    cv::Mat image;
    for (const fs::path& f : frames) {
      ASSERT_TRUE(capture.read(image)) << f;
      ASSERT_EQ(cv::norm(image, cv::imread(f.string(), cv::IMREAD_COLOR), cv::NORM_INF), 0.0) << f;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path gt() { return dir_ / "otb" / "groundtruth_rect.txt"; }

  /// Runs `track ARGS -t tm --json J --output R` and returns the JSON summary (null when the run failed).
  static nlohmann::json track(const std::string& args, const std::string& tag, CliResult& r) {
    const fs::path json = dir_ / (tag + ".json");
    r = run_cli("track " + args + " -t tm --json " + json.string() + " --output " + (dir_ / (tag + ".txt")).string());
    if (r.exit_code != 0) return nullptr;
    return nlohmann::json::parse(std::ifstream(json));
  }

  static fs::path dir_;
};
fs::path CliGroundTruth::dir_;

TEST_F(CliGroundTruth, VideoAndImageFolderScoreLikeTheOtbFolder) {
  CliResult otb_run, video_run, folder_run;
  const nlohmann::json otb = track((dir_ / "otb").string(), "otb", otb_run);
  ASSERT_EQ(otb_run.exit_code, 0) << otb_run.output;
  const nlohmann::json video =
      track((dir_ / "frames.avi").string() + " --groundtruth " + gt().string(), "video", video_run);
  ASSERT_EQ(video_run.exit_code, 0) << video_run.output;
  const nlohmann::json folder =
      track((dir_ / "otb" / "img").string() + " --groundtruth " + gt().string(), "folder", folder_run);
  ASSERT_EQ(folder_run.exit_code, 0) << folder_run.output;

  // Same frames, same first box, same boxes: the same accuracy fields with the same values.
  EXPECT_EQ(read_text_file(dir_ / "video.txt"), read_text_file(dir_ / "otb.txt"));
  EXPECT_EQ(read_text_file(dir_ / "folder.txt"), read_text_file(dir_ / "otb.txt"));
  for (const char* key : {"frames_scored", "auc", "precision20", "normalized_precision", "mean_iou", "success_curve",
                          "precision_curve"}) {
    ASSERT_TRUE(otb.contains(key)) << key;
    EXPECT_EQ(video[key], otb[key]) << key;
    EXPECT_EQ(folder[key], otb[key]) << key;
  }
  EXPECT_EQ(video["frames_scored"], kFrames);
  EXPECT_EQ(video["init"], "groundtruth");
  for (const CliResult* r : {&video_run, &folder_run}) {
    EXPECT_NE(r->output.find("  accuracy   AUC " + fmt_auc(otb["auc"].get<double>())), std::string::npos) << r->output;
  }
}

TEST_F(CliGroundTruth, MissingFileIsAnErrorNamingIt) {
  CliResult r;
  track((dir_ / "frames.avi").string() + " --groundtruth " + (dir_ / "nosuch.txt").string(), "missing", r);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tmtrack: error: --groundtruth: cannot read '" + (dir_ / "nosuch.txt").string() +
                          "': no such file"),
            std::string::npos)
      << r.output;
}

TEST_F(CliGroundTruth, MalformedLineIsAnErrorNamingFileAndLine) {
  std::string text = read_text_file(gt());
  const std::size_t third = text.find('\n', text.find('\n') + 1) + 1;
  text.insert(third, "12,30,x,20\n");  // line 3
  write_file_atomic(dir_ / "bad.txt", text);
  CliResult r;
  track((dir_ / "frames.avi").string() + " --groundtruth " + (dir_ / "bad.txt").string(), "bad", r);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tmtrack: error: --groundtruth: " + (dir_ / "bad.txt").string() + ":3: 'x' is not a number"),
            std::string::npos)
      << r.output;
}

TEST_F(CliGroundTruth, FewerLinesThanFramesIsAnErrorNamingTheFirstMissingLine) {
  const std::vector<std::string> lines = lines_of(gt());
  std::string text;
  for (int i = 0; i < 30; ++i) text += lines[static_cast<std::size_t>(i)] + "\n";
  write_file_atomic(dir_ / "short.txt", text);
  const std::string expected = "tmtrack: error: --groundtruth " + (dir_ / "short.txt").string() + ":31: missing";
  // An image folder knows its frame count: refused before any work.
  CliResult folder;
  track((dir_ / "otb" / "img").string() + " --groundtruth " + (dir_ / "short.txt").string(), "short_folder", folder);
  EXPECT_EQ(folder.exit_code, 1) << folder.output;
  EXPECT_NE(folder.output.find(expected), std::string::npos) << folder.output;
  EXPECT_FALSE(fs::exists(dir_ / "short_folder.txt"));
  // A video is checked as it is read: the run stops at frame 31 with a result line for each frame before it.
  CliResult video;
  track((dir_ / "frames.avi").string() + " --groundtruth " + (dir_ / "short.txt").string(), "short_video", video);
  EXPECT_EQ(video.exit_code, 1) << video.output;
  EXPECT_NE(video.output.find(expected), std::string::npos) << video.output;
  EXPECT_EQ(lines_of(dir_ / "short_video.txt").size(), 30u);
  // --max-frames within the file's lines is fine.
  CliResult limited;
  const nlohmann::json j = track(
      (dir_ / "otb" / "img").string() + " -n 30 --groundtruth " + (dir_ / "short.txt").string(), "limited", limited);
  ASSERT_EQ(limited.exit_code, 0) << limited.output;
  EXPECT_EQ(j["frames_scored"], 30);
}

}  // namespace
}  // namespace tmtrack::test
