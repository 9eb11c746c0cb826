// `tmtrack eval`'s report when not everything ran: the baseline not run, a sequence without results, an attribute
// without a sequence; its help and its progress off a terminal. And what the plots draw (lost frames break a curve,
// each tracker of the speed–accuracy plot is labelled).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/eval/plot.hpp"
#include "tmtrack/eval/report.hpp"
#include "tmtrack/io/track_csv.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

class CliEvalReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fresh_dir("eval_partial");
    SceneOptions options;
    options.frames = 25;
    options.size = {240, 180};
    options.seed = 4;
    write_scene(*make_scene(SceneKind::satellite, options), root_ / "data" / "sat");
    write_scene(*make_scene(SceneKind::ground, options), root_ / "data" / "ground");
    write_scene(*make_scene(SceneKind::satellite, options), root_ / "data" / "broken");
    write_file_atomic(root_ / "data" / "sat" / "SOURCE.txt", "attributes: IV\n");
    write_file_atomic(root_ / "data" / "ground" / "SOURCE.txt", "attributes: IV, SV\n");
    write_file_atomic(root_ / "data" / "broken" / "SOURCE.txt", "attributes: OCC\n");
    // Its first frame unreadable: every run on `broken` fails, so the means are over 2 of the 3 sequences and the
    // attribute OCC has none (as after an eval interrupted before reaching it).
    write_file_atomic(root_ / "data" / "broken" / "img" / "0001.jpg", "not a jpeg");
    // Only mosse: the run figures' default baseline, tm, is not run.
    eval_ = run_cli("eval " + (root_ / "data").string() + " --trackers mosse --figures-sequence sat -o " +
                    (root_ / "out").string());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static CliResult eval_;
};
fs::path CliEvalReport::root_;
CliResult CliEvalReport::eval_;

TEST_F(CliEvalReport, MeansSayOverHowManySequences) {
  EXPECT_EQ(eval_.exit_code, 1) << eval_.output;  // one run failed
  const std::string md = read_text_file(root_ / "out" / "summary.md");
  EXPECT_NE(md.find("2 of 3 with results for mosse"), std::string::npos) << md;
  EXPECT_NE(md.find("| mosse | 2 | "), std::string::npos) << md;
  const std::string html = read_text_file(root_ / "out" / "report.html");
  EXPECT_NE(html.find("2 of 3 with results for mosse"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text_file(root_ / "out" / "summary.json"));
  EXPECT_EQ(j["overall"]["mosse"]["sequences"], 2);
}

TEST_F(CliEvalReport, AttributeWithoutSequenceShowsADash) {
  const std::string md = read_text_file(root_ / "out" / "summary.md");
  EXPECT_NE(md.find("| OCC (0) | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("| SV (1) | "), std::string::npos) << md;
  EXPECT_EQ(md.find("| OCC (0) | 0.000 |"), std::string::npos) << md;
  const std::string html = read_text_file(root_ / "out" / "report.html");
  EXPECT_NE(html.find("<tr><td>OCC (0)</td><td>–</td></tr>"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text_file(root_ / "out" / "summary.json"));
  EXPECT_TRUE(j["per_attribute"]["OCC"]["mosse"]["auc"].is_null()) << j["per_attribute"].dump(2);
  EXPECT_TRUE(j["per_attribute"]["SV"]["mosse"]["auc"].is_number());
}

TEST_F(CliEvalReport, NoComparisonWithABaselineThatWasNotRun) {
  const std::string html = read_text_file(root_ / "out" / "report.html");
  ASSERT_NE(html.find("Paper-style figures: mosse on sat"), std::string::npos);
  EXPECT_EQ(html.find("vs tm"), std::string::npos);
  EXPECT_EQ(html.find("0.00 ms (tm)"), std::string::npos);
  EXPECT_NE(html.find("tm was not run on this sequence"), std::string::npos);
}

TEST_F(CliEvalReport, OffATerminalOneProgressLinePerFinishedRun) {
  // The test's pipe is not a terminal: no bar, a line per run (two ran, one failed and says why).
  EXPECT_EQ(count_of(eval_.output, "[info] eval "), 2u) << eval_.output;
  EXPECT_NE(eval_.output.find("[info] eval 3/3: mosse on sat done"), std::string::npos) << eval_.output;
  EXPECT_NE(eval_.output.find("mosse on broken failed"), std::string::npos) << eval_.output;
  EXPECT_EQ(eval_.output.find('\r'), std::string::npos);
}

TEST(CliEvalInterrupted, MeansAreOverTheFinishedSequencesAndSaySo) {
  const fs::path root = fresh_dir("eval_interrupted");
  SceneOptions options;
  options.size = {240, 180};
  options.frames = 8;
  write_scene(*make_scene(SceneKind::satellite, options), root / "data" / "a_short");
  options.frames = 1500;  // csrt takes seconds on it: the signal arrives mid-run
  write_scene(*make_scene(SceneKind::satellite, options), root / "data" / "b_long");
  const CliResult r =
      interrupt_cli("eval " + (root / "data").string() + " --trackers csrt -o " + (root / "out").string(),
                    result_path(root / "out", make_result_set("csrt"), "a_short"), 1, 0.5, root);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("[info] eval 1/2: csrt on a_short done"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[info] eval 2/2: csrt on b_long interrupted"), std::string::npos) << r.output;
  const std::string md = read_text_file(root / "out" / "summary.md");
  EXPECT_NE(md.find("2 in the dataset; 1 of 2 with results for csrt"), std::string::npos) << md;
  EXPECT_NE(md.find("| csrt | 1 | "), std::string::npos) << md;
  fs::remove_all(root);
}

// Interrupted before any pair finished (issue 31 item 2): exit 3 as the README promises, the summaries written with
// what there is (nothing), and no chart that cannot be drawn (it made gnuplot fail: "x range is invalid", exit 1).
TEST(CliEvalInterrupted, BeforeAnyPairFinishedExits3AndDrawsNoEmptyChart) {
  const fs::path root = fresh_dir("eval_interrupted_early");
  SceneOptions options;
  options.size = {240, 180};
  options.frames = 1500;  // csrt takes seconds on it: the signal arrives mid-run
  write_scene(*make_scene(SceneKind::satellite, options), root / "data" / "long");
  const fs::path out = root / "out";
  // params.json is written before any pair runs.
  const CliResult r = interrupt_cli("eval " + (root / "data").string() + " --trackers csrt --figures-sequence long -o " +
                                        out.string(),
                                    result_dir(out, make_result_set("csrt")) / "params.json", 1, 0.5, root);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(r.output.find("gnuplot failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("csrt on long interrupted"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(read_text_file(out / "summary.json"));
  EXPECT_EQ(j["overall"]["csrt"]["sequences"], 0);
  EXPECT_TRUE(j["overall"]["csrt"]["auc"].is_null());
  EXPECT_TRUE(j["overall"]["csrt"]["false_claim_rate"].is_null());
  EXPECT_EQ(j["missing"], nlohmann::json::array({"csrt/long"}));
  EXPECT_NE(read_text_file(out / "summary.md").find("| csrt | 0 | – |"), std::string::npos);
  const std::string html = read_text_file(out / "report.html");
  EXPECT_NE(html.find("0 of 1 with results for csrt"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);  // nothing to draw, nothing embedded
  for (const char* png : {"success.png", "precision.png", "auc_per_sequence.png", "speed_vs_accuracy.png",
                          "long_term_pr.png"}) {
    EXPECT_FALSE(fs::exists(out / "plots" / png)) << png;
  }
  fs::remove_all(root);
}

// The run figures (issue 31 item 13): by default of the project's own tracker, not of the first listed; a tracker
// without predictions gets no prediction figures (they were empty "no data" panels).
TEST(CliEvalFigures, DefaultToTheProjectsOwnTrackerWithoutEmptyPanels) {
  const fs::path root = fresh_dir("eval_figures");
  SceneOptions options;
  options.size = {240, 180};
  options.frames = 12;
  write_scene(*make_scene(SceneKind::satellite, options), root / "data" / "sat");
  const fs::path out = root / "out";
  const CliResult r = run_cli("eval " + (root / "data").string() + " --trackers kcf,tm -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = read_text_file(out / "report.html");
  EXPECT_NE(html.find("Paper-style figures: tm on sat"), std::string::npos);
  EXPECT_NE(html.find("tm makes no predictions"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "plots" / "run_tm_sat_centroid_x.png"));
  EXPECT_TRUE(fs::exists(out / "plots" / "run_tm_sat_time.png"));
  EXPECT_FALSE(fs::exists(out / "plots" / "run_tm_sat_prediction_error.png"));
  EXPECT_FALSE(fs::exists(out / "plots" / "run_tm_sat_path.png"));
  EXPECT_FALSE(fs::exists(out / "plots" / "run_kcf_sat_centroid_x.png"));
  fs::remove_all(root);
}

// A lost frame's prediction (dtm's ran out to y = -1500 px on a 704x400 frame) is not part of the prediction error
// or the path: the figures and their statistics are those of the frames the tracker acted on.
TEST(RunFigures, LeaveOutThePredictionsOfLostFrames) {
  const fs::path dir = fresh_dir("run_figures_lost");
  std::string csv = track_csv_header();
  for (std::size_t i = 0; i < 5; ++i) {
    FrameRecord f;
    f.index = i;
    f.name = "frame " + std::to_string(i + 1);
    f.result.status = i == 3 ? Status::lost : Status::tracking;
    if (f.result.status != Status::lost) f.result.box = Box{100.0 + static_cast<double>(i), 100, 20, 20};
    f.result.measured = {110.0 + static_cast<double>(i), 110};
    f.result.predicted = i == 3 ? Point{110, -1500} : Point{111.0 + static_cast<double>(i), 110};
    f.result.update_ms = 1.0;
    csv += track_csv_row(f);
  }
  write_file_atomic(dir / "run.csv", csv);
  const BoxSequence truth(5, Box{100, 100, 20, 20});
  const RunFigures f = write_run_figures(dir / "run.csv", dir / "none.csv", truth, "seq", "dtm", "tm", dir);
  EXPECT_EQ(f.predicted_frames, 4u);
  EXPECT_DOUBLE_EQ(f.max_err_y, 0.0);
  EXPECT_DOUBLE_EQ(f.max_err_d, 1.0);
  EXPECT_TRUE(fs::exists(dir / "run_dtm_seq_path.png"));
  EXPECT_TRUE(fs::exists(dir / "run_dtm_seq_prediction_error.png"));
  fs::remove_all(dir);
}

TEST(CliEvalHelp, DocumentsTheResultLayout) {
  const CliResult r = run_cli("eval --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* line : {"results/<tracker>/<KEY>/params.json", "results/<tracker>/<KEY>/<sequence>.txt",
                           "results/<tracker>/<KEY>/<sequence>_time.txt",
                           "results/<tracker>/<KEY>/<sequence>_frames.csv", "summary.json", "--scheduler", "--sweep"}) {
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  }
}

TEST(Plot, LostFramesBreakTheCurve) {
  LineChart chart{"centroid", "frame", "x"};
  chart.series = {{"tracker", {1, 2, 3, 4, 5, 6}, {10, 11, NAN, NAN, 14, 15}}};
  const std::string script = gnuplot_script(chart, "c.png");
  // Two runs of points separated by a blank line, which gnuplot does not join; no NaN row to draw across.
  EXPECT_NE(script.find("1 10\n2 11\n\n5 14\n6 15\nEOD"), std::string::npos) << script;
  EXPECT_EQ(count_of(script, "NaN"), 1u) << script;  // only in `set datafile missing`
}

TEST(Plot, PointLabelsAreDrawnBesideTheirPoints) {
  LineChart chart{"speed", "ms", "AUC"};
  chart.series = {{"kcf", {2.5}, {0.4}, Series::Style::markers}, {"tm", {12}, {0.3}, Series::Style::markers}};
  chart.labels = {{"kcf", 2.5, 0.4}, {"tm", 12, 0.3}, {"never run", NAN, NAN}};
  const std::string script = gnuplot_script(chart, "s.png");
  EXPECT_NE(script.find("'kcf' at 2.5,0.4"), std::string::npos) << script;
  EXPECT_NE(script.find("'tm' at 12,0.3"), std::string::npos) << script;
  EXPECT_EQ(script.find("never run"), std::string::npos) << script;
}

}  // namespace
}  // namespace tmtrack::test
