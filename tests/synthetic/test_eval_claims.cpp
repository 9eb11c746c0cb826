// `tmtrack eval`'s status measures end to end: the false-claim and missed rates and the long-term precision, recall
// and F (include/tmtrack/eval/metrics.hpp) in summary.json, recomputed here, independently, from the `status`,
// `score` and `iou` columns of the eval's own `_frames.csv`, and the `iou` column from its boxes and the ground
// truth. The ground truth of one sequence is moved off the target for 8 frames (claims there are false) and is
// absent for 3 (left out of the rates; claims there count IoU 0 in the long-term precision).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kTrackers = {"dtm", "tm", "kcf"};
const std::vector<std::string> kSequences = {"ground", "sat"};

struct Row {
  std::size_t frame = 0;
  std::string status;
  double score = NAN;
  double iou = NAN;
  double x = NAN, y = NAN, w = NAN, h = NAN;
};

double cell(const std::string& s) { return s == "nan" || s.empty() ? NAN : std::stod(s); }

// The CSV read by its header's column names (not through the library's reader).
std::vector<Row> read_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> column;
  {
    std::stringstream header(line);
    std::string name;
    for (std::size_t i = 0; std::getline(header, name, ','); ++i) column[name] = i;
  }
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (line.back() == ',') cells.emplace_back();
    Row r;
    r.frame = static_cast<std::size_t>(std::stoul(cells.at(column.at("frame"))));
    r.status = cells.at(column.at("status"));
    r.score = cell(cells.at(column.at("score")));
    r.iou = cell(cells.at(column.at("iou")));
    r.x = cell(cells.at(column.at("x")));
    r.y = cell(cells.at(column.at("y")));
    r.w = cell(cells.at(column.at("w")));
    r.h = cell(cells.at(column.at("h")));
    rows.push_back(r);
  }
  return rows;
}

bool claimed(const Row& r) { return r.status == "tracking" || r.status == "reacquired"; }

// Pr(τ), Re(τ) of one sequence, by brute force over its frames after the first.
std::pair<double, double> pr_re(const std::vector<Row>& rows, double threshold) {
  double sum = 0;
  std::size_t predictions = 0, visible = 0;
  for (const Row& r : rows) {
    if (r.frame == 1) continue;
    visible += std::isnan(r.iou) ? 0 : 1;
    const double score = std::isnan(r.score) ? 1.0 : r.score;
    if (!claimed(r) || score < threshold) continue;
    ++predictions;
    sum += std::isnan(r.iou) ? 0.0 : r.iou;
  }
  if (predictions == 0) return {1.0, 0.0};
  return {sum / static_cast<double>(predictions), sum / static_cast<double>(visible)};
}

double f_of(double p, double r) { return p + r > 0 ? 2 * p * r / (p + r) : 0.0; }

// max F over the thresholds `taus` of Pr and Re averaged over `sequences`.
double best_f(const std::vector<std::vector<Row>>& sequences, const std::set<double>& taus) {
  double best = 0;
  for (const double t : taus) {
    double p = 0, r = 0;
    for (const auto& rows : sequences) {
      const auto [sp, sr] = pr_re(rows, t);
      p += sp;
      r += sr;
    }
    const double n = static_cast<double>(sequences.size());
    best = std::max(best, f_of(p / n, r / n));
  }
  return best;
}

std::set<double> thresholds_of(const std::vector<Row>& rows) {
  std::set<double> taus;
  for (const Row& r : rows) {
    if (r.frame > 1 && claimed(r)) taus.insert(std::isnan(r.score) ? 1.0 : r.score);
  }
  return taus;
}

class EvalClaims : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fresh_dir("eval_claims");
    SceneOptions options;
    options.frames = 40;
    options.size = {240, 180};
    options.seed = 5;
    write_scene(*make_scene(SceneKind::satellite, options), root_ / "data" / "sat");
    write_scene(*make_scene(SceneKind::ground, options), root_ / "data" / "ground");
    // sat: frames 11–18 with the truth moved 150 px away from the target, frames 25–27 without truth.
    const fs::path gt_file = root_ / "data" / "sat" / "groundtruth_rect.txt";
    BoxSequence gt = read_otb_boxes(gt_file);
    for (std::size_t i = 10; i < 18; ++i) gt[i]->x = std::fmod(gt[i]->x + 150.0, 240.0 - gt[i]->width);
    for (std::size_t i = 24; i < 27; ++i) gt[i].reset();
    write_file_atomic(gt_file, format_otb_boxes(gt));
    eval_ = run_cli("eval " + (root_ / "data").string() + " --trackers dtm,tm,kcf -o " + (root_ / "out").string());
    summary_ = nlohmann::json::parse(read_text_file(root_ / "out" / "summary.json"));
    for (const auto& t : kTrackers) {
      for (const auto& s : kSequences) {
        rows_[t][s] = read_rows(result_path(root_ / "out", make_result_set(t), s, "_frames"));
      }
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static const nlohmann::json& per_sequence(const std::string& tracker, const std::string& sequence) {
    for (const auto& r : summary_["per_sequence"]) {
      if (r["tracker"] == tracker && r["sequence"] == sequence) return r;
    }
    throw std::runtime_error("no per-sequence entry " + tracker + "/" + sequence);
  }
  static fs::path root_;
  static CliResult eval_;
  static nlohmann::json summary_;
  static std::map<std::string, std::map<std::string, std::vector<Row>>> rows_;
};
fs::path EvalClaims::root_;
CliResult EvalClaims::eval_;
nlohmann::json EvalClaims::summary_;
std::map<std::string, std::map<std::string, std::vector<Row>>> EvalClaims::rows_;

TEST_F(EvalClaims, TheIouColumnIsTheBoxAgainstTheTruth) {
  ASSERT_EQ(eval_.exit_code, 0) << eval_.output;
  for (const auto& s : kSequences) {
    const BoxSequence gt = read_otb_boxes(root_ / "data" / s / "groundtruth_rect.txt");
    for (const auto& t : kTrackers) {
      const auto& rows = rows_[t][s];
      ASSERT_EQ(rows.size(), 40u) << t << "/" << s;
      for (const Row& r : rows) {
        const auto& truth = gt[r.frame - 1];
        if (!truth) {
          EXPECT_TRUE(std::isnan(r.iou)) << t << "/" << s << " frame " << r.frame;
          continue;
        }
        const Box box{r.x, r.y, r.w, r.h};
        const double expected = box.valid() ? iou(box, *truth) : 0.0;
        EXPECT_NEAR(r.iou, expected, 1e-3) << t << "/" << s << " frame " << r.frame;
      }
    }
  }
}

TEST_F(EvalClaims, RatesAndCountsPerSequenceAreThoseOfTheFramesCsv) {
  ASSERT_EQ(eval_.exit_code, 0) << eval_.output;
  std::size_t false_on_moved_truth = 0;
  for (const auto& t : kTrackers) {
    for (const auto& s : kSequences) {
      std::size_t claimed_n = 0, false_n = 0, unclaimed_n = 0, missed_n = 0, visible_n = 0;
      for (const Row& r : rows_[t][s]) {
        if (r.frame == 1 || std::isnan(r.iou)) continue;  // the initial box; no truth
        ++visible_n;
        if (claimed(r)) {
          ++claimed_n;
          false_n += r.iou < 0.1 ? 1 : 0;
          if (s == "sat" && r.frame >= 11 && r.frame <= 18 && r.iou < 0.1) ++false_on_moved_truth;
        } else {
          ++unclaimed_n;
          missed_n += r.iou >= 0.5 ? 1 : 0;
        }
      }
      const auto& j = per_sequence(t, s);
      EXPECT_EQ(j["visible_frames"], visible_n) << t << "/" << s;
      EXPECT_EQ(j["claimed_frames"], claimed_n) << t << "/" << s;
      EXPECT_EQ(j["false_claims"], false_n) << t << "/" << s;
      EXPECT_EQ(j["unclaimed_frames"], unclaimed_n) << t << "/" << s;
      EXPECT_EQ(j["missed_frames"], missed_n) << t << "/" << s;
      if (claimed_n) {
        EXPECT_DOUBLE_EQ(j["false_claim_rate"].get<double>(), double(false_n) / double(claimed_n)) << t << "/" << s;
      } else {
        EXPECT_TRUE(j["false_claim_rate"].is_null()) << t << "/" << s;
      }
      if (unclaimed_n) {
        EXPECT_DOUBLE_EQ(j["missed_rate"].get<double>(), double(missed_n) / double(unclaimed_n)) << t << "/" << s;
      } else {
        EXPECT_TRUE(j["missed_rate"].is_null()) << t << "/" << s;
      }
    }
    EXPECT_EQ(per_sequence(t, "sat")["visible_frames"], 36) << t;  // 39 after the first, 3 without truth
  }
  // The moved truth makes the trackers' claims there false: the measure sees them.
  EXPECT_GT(false_on_moved_truth, 0u);
}

TEST_F(EvalClaims, LongTermFPerSequenceIsTheMaximumOverItsScores) {
  ASSERT_EQ(eval_.exit_code, 0) << eval_.output;
  for (const auto& t : kTrackers) {
    for (const auto& s : kSequences) {
      const auto& rows = rows_[t][s];
      EXPECT_NEAR(per_sequence(t, s)["lt_f"].get<double>(), best_f({rows}, thresholds_of(rows)), 1e-9)
          << t << "/" << s;
    }
  }
  // kcf has no score: its confidence is constant, one threshold, Pr = mean IoU of its claims.
  const auto& kcf = per_sequence("kcf", "ground");
  EXPECT_DOUBLE_EQ(kcf["lt_threshold"].get<double>(), 1.0);
  EXPECT_NEAR(kcf["lt_precision"].get<double>(), pr_re(rows_["kcf"]["ground"], 1.0).first, 1e-9);
}

TEST_F(EvalClaims, OverallPoolsTheCountsAndAveragesPrecisionAndRecallPerThreshold) {
  ASSERT_EQ(eval_.exit_code, 0) << eval_.output;
  for (const auto& t : kTrackers) {
    const auto& o = summary_["overall"][t];
    std::size_t claimed_n = 0, false_n = 0, unclaimed_n = 0, missed_n = 0;
    std::vector<std::vector<Row>> sequences;
    std::set<double> taus;
    for (const auto& s : kSequences) {
      const auto& j = per_sequence(t, s);
      claimed_n += j["claimed_frames"].get<std::size_t>();
      false_n += j["false_claims"].get<std::size_t>();
      unclaimed_n += j["unclaimed_frames"].get<std::size_t>();
      missed_n += j["missed_frames"].get<std::size_t>();
      sequences.push_back(rows_[t][s]);
      const auto mine = thresholds_of(rows_[t][s]);
      taus.insert(mine.begin(), mine.end());
    }
    EXPECT_EQ(o["claim_sequences"], 2) << t;
    EXPECT_EQ(o["claimed_frames"], claimed_n) << t;
    EXPECT_EQ(o["false_claims"], false_n) << t;
    EXPECT_EQ(o["unclaimed_frames"], unclaimed_n) << t;
    EXPECT_EQ(o["missed_frames"], missed_n) << t;
    ASSERT_GT(claimed_n, 0u) << t;
    EXPECT_DOUBLE_EQ(o["false_claim_rate"].get<double>(), double(false_n) / double(claimed_n)) << t;
    EXPECT_NEAR(o["lt_f"].get<double>(), best_f(sequences, taus), 1e-9) << t;
    // The curve: one point per threshold of the union, descending; the reported point is on it.
    const auto& curve = o["long_term_curve"];
    EXPECT_EQ(curve["threshold"].size(), taus.size()) << t;
    const auto& f = curve["f"];
    EXPECT_NEAR(*std::max_element(f.begin(), f.end()), o["lt_f"].get<double>(), 1e-12) << t;
  }
}

TEST_F(EvalClaims, EveryReportShowsTheStatusMeasures) {
  ASSERT_EQ(eval_.exit_code, 0) << eval_.output;
  const std::string md = read_text_file(root_ / "out" / "summary.md");
  EXPECT_NE(md.find("| tracker | sequences | success AUC | precision@20 | norm. precision | mean IoU | false-claim | "
                    "missed | LT Pr | LT Re | LT F | ms/frame | p99 ms | frames (results / scored) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("False-claim rate per sequence"), std::string::npos) << md;
  EXPECT_NE(md.find("Missed rate per sequence"), std::string::npos) << md;
  EXPECT_NE(md.find("Long-term F per sequence"), std::string::npos) << md;
  // The false-claim cell of tm on sat: its rate with its counts.
  const auto& tm = per_sequence("tm", "sat");
  const std::size_t f = tm["false_claims"], c = tm["claimed_frames"];
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.1f %% (%zu/%zu)", 100.0 * double(f) / double(c), f, c);
  EXPECT_NE(md.find(cell), std::string::npos) << cell << "\n" << md;
  const std::string html = read_text_file(root_ / "out" / "report.html");
  for (const char* id : {"per-sequence-false-claim", "per-sequence-missed", "per-sequence-lt-f"}) {
    EXPECT_NE(html.find(std::string("<table id=\"") + id + "\">"), std::string::npos) << id;
  }
  EXPECT_NE(html.find("<th>LT F</th>"), std::string::npos);
  EXPECT_NE(html.find("alt=\"long_term_pr.png\""), std::string::npos);
  EXPECT_TRUE(fs::exists(root_ / "out" / "plots" / "long_term_pr.png"));
}

}  // namespace
}  // namespace tmtrack::test
