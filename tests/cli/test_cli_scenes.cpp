// `tmtrack scenes`: runs trackers over seeds and sizes of a synthetic scene, judges each run, and refuses bad
// input with a one-line error before any run starts.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cli_runner.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

void expect_clean_failure(const CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
}

TEST(CliScenes, JudgesEveryRunAndWritesOneCsvLineEach) {
  const fs::path dir = fresh_dir("scenes");
  const fs::path csv = dir / "runs.csv";
  const CliResult r = run_cli("scenes --seeds 1 --sizes 480x360 --trackers dtm,tm --jobs 2 --csv " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // dtm keeps this one (a development seed); tm, with its first-frame template, follows the plate.
  EXPECT_NE(r.output.find("occlusion seed 1 480x360     dtm      pass"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("dtm: 1 of 1 runs passed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tm: 0 of 1 runs passed"), std::string::npos) << r.output;
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("scene,seed,width,height,tracker,passed,", 0), 0u) << header;
  int lines = 0, dtm_passed = 0;
  while (std::getline(in, line)) {
    ++lines;
    if (line.rfind("occlusion,1,480,360,dtm,1,", 0) == 0) ++dtm_passed;
  }
  EXPECT_EQ(lines, 2);
  EXPECT_EQ(dtm_passed, 1);
}

TEST(CliScenes, AConditionLabelsTheRunsAndFillsTheCsvColumn) {
  const fs::path dir = fresh_dir("scenes_condition");
  const fs::path csv = dir / "runs.csv";
  const CliResult r = run_cli("scenes --scene satellite --condition noise --seeds 1 --sizes 160x120 --frames 5 "
                              "--trackers tm --csv " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("satellite/noise seed 1 160x120     tm "), std::string::npos) << r.output;
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  EXPECT_EQ(header.substr(header.size() - 10), ",condition") << header;
  EXPECT_EQ(line.rfind("satellite,1,160,120,tm,", 0), 0u) << line;
  EXPECT_EQ(line.substr(line.size() - 6), ",noise") << line;
}

TEST(CliScenes, BadSeedsSizesNamesAndParametersAreErrors) {
  expect_clean_failure(run_cli("scenes --seeds 5-2"), "runs backwards");
  expect_clean_failure(run_cli("scenes --seeds 1,x"), "--seeds must list seeds");
  expect_clean_failure(run_cli("scenes --seeds ,"), "names no seed");
  expect_clean_failure(run_cli("scenes --sizes 640"), "WIDTHxHEIGHT");
  expect_clean_failure(run_cli("scenes --sizes 32x32"), "--sizes must be at least 64x64");
  expect_clean_failure(run_cli("scenes --trackers dtm,nope"), "nope");
  expect_clean_failure(run_cli("scenes --scene nowhere"), "nowhere");
  expect_clean_failure(run_cli("scenes --scene-set bogus=1"), "bogus");
  expect_clean_failure(run_cli("scenes --condition fog"), "known conditions: none, illumination");
  expect_clean_failure(run_cli("scenes --scene ground --condition blur"), "not to ground");
  expect_clean_failure(run_cli("scenes --set dtm.grey_weight=-1"), "grey_weight");
  expect_clean_failure(run_cli("scenes --frames 1"), "--frames");
  const fs::path file = fresh_dir("scenes_bad") / "a_file";
  std::ofstream(file) << "not a folder\n";
  expect_clean_failure(run_cli("scenes --csv " + (file / "x.csv").string()), (file / "x.csv").string());
}

}  // namespace
}  // namespace tmtrack::test
