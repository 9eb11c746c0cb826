// `tmtrack eval` keys its results by the tracker's full parameter set (issue 19): a resumed run reuses only results
// of the same parameters, a changed parameter computes new ones beside the old, and a sweep evaluates every point
// of its grid, each under its own key, with a table of the points in the report.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "cli_runner.hpp"
#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

class CliEvalKeys : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fresh_dir("eval_keys");
    SceneOptions options;
    options.frames = 15;
    options.size = {160, 120};
    options.seed = 3;
    write_scene(*make_scene(SceneKind::satellite, options), root_ / "data" / "sat");
    write_scene(*make_scene(SceneKind::ground, options), root_ / "data" / "ground");
  }
  void TearDown() override { fs::remove_all(root_); }
  [[nodiscard]] CliResult eval(const std::string& extra) const {
    return run_cli("eval " + (root_ / "data").string() + " -o " + (root_ / "out").string() + " " + extra);
  }
  fs::path root_;
};

TEST_F(CliEvalKeys, ChangedParameterComputesNewResultsAndKeepsTheOld) {
  const ResultSet defaults = make_result_set("dtm");
  const ResultSet unverified = make_result_set("dtm", {{"verify", "false"}});
  ASSERT_NE(defaults.key, unverified.key);
  EXPECT_EQ(make_result_set("dtm", {{"verify", "true"}}).key, defaults.key);  // a default given is the default

  const CliResult first = eval("--trackers dtm");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("2 runs, 0 already present"), std::string::npos) << first.output;
  const fs::path old_boxes = result_path(root_ / "out", defaults, "sat");
  const std::string old_text = read_text_file(old_boxes);

  const CliResult again = eval("--trackers dtm");
  EXPECT_NE(again.output.find("0 runs, 2 already present"), std::string::npos) << again.output;

  // The issue's report: this printed "0 runs, 3 already present" and credited the old results.
  const CliResult changed = eval("--trackers dtm --set dtm.verify=false");
  ASSERT_EQ(changed.exit_code, 0) << changed.output;
  EXPECT_NE(changed.output.find("2 runs, 0 already present"), std::string::npos) << changed.output;
  for (const char* seq : {"sat", "ground"}) {
    EXPECT_TRUE(result_present(root_ / "out", unverified, seq)) << seq;
    EXPECT_TRUE(result_present(root_ / "out", defaults, seq)) << seq;
  }
  EXPECT_EQ(read_text_file(old_boxes), old_text);  // the old results stay, untouched, under their own key
  const auto params = nlohmann::json::parse(read_text_file(result_dir(root_ / "out", unverified) / "params.json"));
  EXPECT_EQ(params["key"], unverified.key);
  EXPECT_EQ(params["params"]["verify"], "false");
  EXPECT_EQ(params["overrides"]["verify"], "false");
  EXPECT_EQ(
      nlohmann::json::parse(read_text_file(result_dir(root_ / "out", defaults) / "params.json"))["params"]["verify"],
      "true");
  // The report names the key and the parameters given.
  const auto summary = nlohmann::json::parse(read_text_file(root_ / "out" / "summary.json"));
  ASSERT_EQ(summary["result_sets"].size(), 1u);
  EXPECT_EQ(summary["result_sets"][0]["key"], unverified.key);
  EXPECT_EQ(summary["result_sets"][0]["params"]["verify"], "false");
  const std::string md = read_text_file(root_ / "out" / "summary.md");
  EXPECT_NE(md.find("| dtm | " + unverified.key + " | verify=false |"), std::string::npos) << md;

  // Back to the defaults: resumed from their key, nothing recomputed.
  const CliResult back = eval("--trackers dtm --set dtm.verify=true");
  EXPECT_NE(back.output.find("0 runs, 2 already present"), std::string::npos) << back.output;
}

TEST_F(CliEvalKeys, ResultsOfTheLayoutWithoutKeysAreNotReused) {
  write_file_atomic(root_ / "out" / "results" / "tm" / "sat.txt", "1,1,10,10\n");
  write_file_atomic(root_ / "out" / "results" / "tm" / "sat_time.txt", "0.001\n");
  const CliResult r = eval("--trackers tm");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 runs, 0 already present"), std::string::npos) << r.output;
}

TEST_F(CliEvalKeys, ParamsFileOfOtherParametersStopsTheRun) {
  const ResultSet tm = make_result_set("tm");
  ASSERT_EQ(eval("--trackers tm").exit_code, 0);
  const fs::path file = result_dir(root_ / "out", tm) / "params.json";
  auto j = nlohmann::json::parse(read_text_file(file));
  ASSERT_FALSE(j["params"].empty());
  j["params"].begin().value() = "12345";
  write_file_atomic(file, j.dump(2));
  const CliResult r = eval("--trackers tm --force");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("describes other parameters than its key " + tm.key), std::string::npos) << r.output;
}

TEST_F(CliEvalKeys, SweepEvaluatesTheGridWithATableOfPoints) {
  const CliResult r = eval("--trackers dtm,tm --sweep dtm.window_scale=1.5,3 --sweep dtm.verify=true,false");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 4 points of dtm and tm once (no sweep touches it): 5 result sets x 2 sequences.
  EXPECT_NE(r.output.find("10 runs, 0 already present"), std::string::npos) << r.output;
  const auto summary = nlohmann::json::parse(read_text_file(root_ / "out" / "summary.json"));
  ASSERT_EQ(summary["result_sets"].size(), 5u);
  ASSERT_EQ(summary["sweep"].size(), 5u);
  std::set<std::string> keys;
  for (const auto& point : summary["sweep"]) keys.insert(point["key"].get<std::string>());
  EXPECT_EQ(keys.size(), 5u);
  const ResultSet point = make_result_set("dtm", {{"window_scale", "3"}, {"verify", "false"}});
  const std::string label = "dtm@" + point.key;
  ASSERT_TRUE(summary["overall"].contains(label)) << summary["overall"].dump();
  bool found = false;
  for (const auto& p : summary["sweep"]) {
    if (p["label"] != label) continue;
    found = true;
    EXPECT_EQ(p["varying"]["window_scale"], "3");
    EXPECT_EQ(p["varying"]["verify"], "false");
    EXPECT_EQ(p["varying"].size(), 2u);
    EXPECT_EQ(p["auc"], summary["overall"][label]["auc"]);
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(summary["overall"].contains("tm"));  // one set: the tracker's own name
  const std::string md = read_text_file(root_ / "out" / "summary.md");
  EXPECT_NE(md.find("| " + label + " | " + point.key + " | window_scale=3, verify=false | "), std::string::npos) << md;
  EXPECT_NE(read_text_file(root_ / "out" / "report.html").find("<table id=\"sweep\">"), std::string::npos);

  // The grid again with one more value: only the new points run.
  const CliResult more = eval("--trackers dtm,tm --sweep dtm.window_scale=1.5,3,2 --sweep dtm.verify=true,false");
  ASSERT_EQ(more.exit_code, 0) << more.output;
  EXPECT_NE(more.output.find("4 runs, 10 already present"), std::string::npos) << more.output;
}

TEST_F(CliEvalKeys, MalformedSweepIsAUsageError) {
  const CliResult r = eval("--trackers dtm --sweep dtm.window_scale");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("section.field=value1,value2"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace tmtrack::test
