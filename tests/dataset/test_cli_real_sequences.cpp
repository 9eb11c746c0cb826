// Every tracker of `available_trackers()` (tmtrack's own and OpenCV's) through the CLI on a real OTB sequence of
// ../shared/datasets (skipped when it is absent): the JSON summary has the documented keys, and its metrics equal a
// recomputation from the results file alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

const fs::path kDatasets = TMTRACK_DATASETS_DIR;

class CliOnRealSequence : public ::testing::TestWithParam<std::string> {};

std::vector<std::string> every_tracker() {
  std::vector<std::string> names;
  for (const TrackerInfo& t : available_trackers()) names.emplace_back(t.name);
  return names;
}

TEST_P(CliOnRealSequence, JsonSummaryMatchesTheResultsFile) {
  const fs::path seq = kDatasets / "OTB_Deer";
  if (!fs::exists(seq / "groundtruth_rect.txt")) GTEST_SKIP() << "dataset not present: " << seq;
  const std::string& tracker = GetParam();
  const fs::path out = fresh_dir("real_" + tracker);
  const CliResult r = run_cli("track " + seq.string() + " -t " + tracker + " -n 30 -q -o " + (out / "r.txt").string() +
                              " --json " + (out / "s.json").string() + " --csv " + (out / "f.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  nlohmann::json summary;
  std::ifstream(out / "s.json") >> summary;
  for (const char* key : {"tracker", "params", "frames", "update_ms", "status_counts", "auc", "precision20"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  for (const char* key : {"mean", "median", "p99"}) EXPECT_TRUE(summary["update_ms"].contains(key)) << key;
  EXPECT_EQ(summary["tracker"], tracker);
  EXPECT_EQ(summary["frames"], 30);

  // Hand check: score the OTB results file against the ground truth, independently of the CLI.
  BoxSequence results = read_otb_boxes(out / "r.txt");
  BoxSequence truth = read_otb_boxes(seq / "groundtruth_rect.txt");
  ASSERT_EQ(results.size(), 30u);
  truth.resize(30);
  EXPECT_EQ(*results[0], *truth[0]);  // OTB convention: the first line is the initial box
  const OnePassScores s = score_one_pass(results, truth);
  EXPECT_NEAR(summary["auc"].get<double>(), s.auc, 1e-9);
  EXPECT_NEAR(summary["precision20"].get<double>(), s.precision20, 1e-9);

  std::ifstream csv(out / "f.csv");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 31u);  // header + one row per frame
}

INSTANTIATE_TEST_SUITE_P(AllTrackers, CliOnRealSequence, ::testing::ValuesIn(every_tracker()),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

TEST(CliOnRealSequence, RunsTmtracksOwnTrackers) {
  const std::vector<std::string> names = every_tracker();
  for (const char* own : {"dtm", "rtm", "tm"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), own), names.end()) << own;
  }
}

}  // namespace
}  // namespace tmtrack::test
