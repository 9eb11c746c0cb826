// `tmtrack eval` end to end on a small synthetic dataset: result files, scores from them, summary files, plots, and
// an HTML report that headless Chromium renders with every plot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_runner.hpp"
#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

class EvalReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fresh_dir("eval_report");
    SceneOptions options;
    options.frames = 30;
    options.size = {240, 180};
    options.seed = 4;
    write_scene(*make_scene(SceneKind::satellite, options), root_ / "data" / "sat");
    write_scene(*make_scene(SceneKind::ground, options), root_ / "data" / "ground");
    first_ = run_cli("eval " + (root_ / "data").string() + " --trackers tm,mosse -o " + (root_ / "out").string());
    second_ = run_cli("eval " + (root_ / "data").string() + " --trackers tm,mosse -o " + (root_ / "out").string() +
                      " -v");
  }
  static fs::path root_;
  static CliResult first_, second_;
};
fs::path EvalReport::root_;
CliResult EvalReport::first_, EvalReport::second_;

TEST_F(EvalReport, WritesResultFilesAndScoresThem) {
  ASSERT_EQ(first_.exit_code, 0) << first_.output;
  for (const char* tracker : {"tm", "mosse"}) {
    for (const char* seq : {"sat", "ground"}) {
      EXPECT_TRUE(fs::exists(result_path(root_ / "out", make_result_set(tracker), seq))) << tracker << "/" << seq;
      EXPECT_TRUE(fs::exists(result_path(root_ / "out", make_result_set(tracker), seq, "_time")));
      EXPECT_TRUE(fs::exists(result_path(root_ / "out", make_result_set(tracker), seq, "_frames")));
    }
  }
  nlohmann::json summary;
  std::ifstream(root_ / "out" / "summary.json") >> summary;
  EXPECT_EQ(summary["sequences"].size(), 2u);
  EXPECT_TRUE(summary["overall"].contains("tm"));
  for (const char* key : {"auc", "precision20", "normalized_precision", "mean_iou", "fps"}) {
    EXPECT_TRUE(summary["overall"]["tm"].contains(key)) << key;
  }
  // The overall AUC is the mean of the per-sequence AUCs, each scored from the result files.
  const auto sequences = discover_sequences(root_ / "data");
  const EvaluationSummary s = score_experiment(root_ / "out", sequences, {make_result_set("tm")});
  ASSERT_EQ(s.per_sequence.size(), 2u);
  EXPECT_NEAR(summary["overall"]["tm"]["auc"].get<double>(),
              (s.per_sequence[0].scores.auc + s.per_sequence[1].scores.auc) / 2.0, 1e-12);
  EXPECT_NE(read_text_file(root_ / "out" / "summary.md").find("| tm |"), std::string::npos);
}

// Speed per tracker is frame-weighted: the mean and p99 of every update time after the first frame of every sequence
// (from the `_time.txt` files), beside the old mean of per-sequence fps; both frame counts are named.
TEST_F(EvalReport, SpeedIsFrameWeightedAndBothFrameCountsAreNamed) {
  ASSERT_EQ(first_.exit_code, 0) << first_.output;
  nlohmann::json summary;
  std::ifstream(root_ / "out" / "summary.json") >> summary;
  for (const char* tracker : {"tm", "mosse"}) {
    std::vector<double> ms;
    std::size_t lines = 0;
    for (const char* seq : {"sat", "ground"}) {
      std::ifstream in(result_path(root_ / "out", make_result_set(tracker), seq, "_time"));
      std::size_t n = 0;
      for (double s = 0; in >> s; ++n) {
        if (n > 0) ms.push_back(s * 1000.0);  // the first line is the initialisation
      }
      lines += n;
    }
    ASSERT_EQ(ms.size(), 2u * 29u);
    std::sort(ms.begin(), ms.end());
    const double mean = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
    const double p99 = ms[static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(ms.size()))) - 1];
    const auto& o = summary["overall"][tracker];
    EXPECT_NEAR(o["mean_ms_per_frame"].get<double>(), mean, 1e-6 * mean + 1e-9) << tracker;
    EXPECT_NEAR(o["p99_ms_per_frame"].get<double>(), p99, 1e-9) << tracker;
    EXPECT_NEAR(o["fps_frame_weighted"].get<double>(), 1000.0 / mean, 1e-6 * 1000.0 / mean) << tracker;
    EXPECT_TRUE(o.contains("fps")) << tracker;  // the old figure, kept
    EXPECT_EQ(o["timed_frames"], 58) << tracker;
    EXPECT_EQ(o["result_lines"], lines) << tracker;
    EXPECT_EQ(lines, 60u);
    EXPECT_GT(o["frames_scored"].get<std::size_t>(), 0u) << tracker;
    EXPECT_LE(o["frames_scored"].get<std::size_t>(), 60u) << tracker;
  }
  for (const auto& r : summary["per_sequence"]) {
    EXPECT_EQ(r["result_lines"], 30) << r;
    EXPECT_TRUE(r.contains("frames_scored")) << r;
  }
  const std::string md = read_text_file(root_ / "out" / "summary.md");
  EXPECT_NE(md.find("| tracker | sequences | success AUC | precision@20 | norm. precision | mean IoU | false-claim | "
                    "missed | LT Pr | LT Re | LT F | ms/frame | p99 ms | frames (results / scored) |"),
            std::string::npos)
      << md;
  // The mean of per-sequence fps (which short, near-instant sequences dominate: issue 31 item 20) is not printed as
  // a speed; the time per frame is.
  EXPECT_EQ(md.find("fps"), std::string::npos) << md;
  const std::string html = read_text_file(root_ / "out" / "report.html");  // (its base64 images may hold "fps")
  EXPECT_EQ(html.find("<th>fps"), std::string::npos);
  EXPECT_EQ(html.find("seq. mean"), std::string::npos);
}

TEST_F(EvalReport, SecondRunSkipsPairsAlreadyDone) {
  ASSERT_EQ(second_.exit_code, 0) << second_.output;
  EXPECT_NE(second_.output.find("0 runs, 4 already present"), std::string::npos) << second_.output;
}

TEST_F(EvalReport, PlotsArePngImages) {
  for (const char* name : {"success.png", "precision.png", "auc_per_sequence.png", "speed_vs_accuracy.png",
                           "long_term_pr.png", "run_tm_ground_centroid_x.png", "run_tm_ground_time.png"}) {
    const cv::Mat png = cv::imread((root_ / "out" / "plots" / name).string());
    EXPECT_FALSE(png.empty()) << name;
    EXPECT_GT(png.cols, 400) << name;
  }
}

TEST_F(EvalReport, HeadlessChromiumRendersEveryPlot) {
  const fs::path chromium = "/usr/bin/chromium";
  ASSERT_TRUE(fs::exists(chromium)) << "Debian's chromium is needed: scripts/install-deps.sh installs it";
  const fs::path profile = root_ / "chromium-profile";
  const fs::path dom = root_ / "dom.html";
  const std::string command = chromium.string() +
                              " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                              " --disable-background-networking --disable-component-update --disable-sync"
                              " --user-data-dir=" + profile.string() + " --virtual-time-budget=5000 --dump-dom file://" +
                              (root_ / "out" / "report.html").string() + " > " + dom.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string html = read_text_file(dom);
  // 5 summary plots (success, precision, AUC per sequence, speed, long-term precision-recall) + 3 run figures of tm
  // (centroid x and y, time; tm makes no predictions: no prediction figures), all decoded by the browser.
  EXPECT_NE(html.find("8 of 8 plots rendered"), std::string::npos) << html.substr(html.find("render-check"), 120);
  EXPECT_NE(html.find("<table id=\"overall\">"), std::string::npos);
}

}  // namespace
}  // namespace tmtrack::test
