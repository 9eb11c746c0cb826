// The CLI under faults and long runs: SIGINT mid-run, starting from the detector, a one-frame sequence, NaN and
// infinity in numeric inputs, a 5 000-frame stream with bounded memory and identical output on every run.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "long_stream.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

nlohmann::json json_of(const fs::path& path) {
  nlohmann::json j;
  std::ifstream(path) >> j;
  return j;
}

TEST(CliRobustness, SigintKeepsEveryProcessedFrameAndSaysSo) {
  const fs::path dir = fresh_dir("sigint");
  // csrt on 1000 rendered frames takes far longer than the half second between its first frame and the signal.
  const std::string track = std::string(TMTRACK_CLI) + " track 'synth:satellite?frames=1000' -t csrt -q -o " +
                            (dir / "r.txt").string() + " --csv " + (dir / "f.csv").string() + " --json " +
                            (dir / "s.json").string();
  // Signal once the first result line is on disk (the handler is installed by then), however loaded the machine.
  const std::string partial = (dir / "r.txt.partial").string();
  std::ofstream(dir / "run.sh") << "set -m\n" << track << " &\npid=$!\nfor i in $(seq 600); do [ -s " << partial
                                << " ] && break; sleep 0.1; done\nsleep 0.5\nkill -INT $pid\nwait $pid\necho exit=$?\n";
  FILE* pipe = popen(("sh " + (dir / "run.sh").string() + " 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe)) output += buf;
  pclose(pipe);
  EXPECT_NE(output.find("exit=3"), std::string::npos) << output;
  EXPECT_NE(output.find("interrupted after"), std::string::npos) << output;

  const auto results = lines_of(dir / "r.txt");
  const auto csv = lines_of(dir / "f.csv");
  const nlohmann::json summary = json_of(dir / "s.json");
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  const std::size_t frames = summary["frames"].get<std::size_t>();
  EXPECT_GT(frames, 0u);
  EXPECT_LT(frames, 1000u);
  EXPECT_EQ(results.size(), frames);   // one complete line per processed frame
  EXPECT_EQ(csv.size(), frames + 1);   // + header
  EXPECT_NO_THROW(parse_otb_boxes(read_text_file(dir / "r.txt"), "interrupted results"));
  EXPECT_FALSE(fs::exists(dir / "r.txt.partial"));
}

TEST(CliRobustness, TrackStartsFromTheDetectorWithoutBoxOrGroundTruth) {
  const fs::path dir = fresh_dir("detector_start");
  SceneOptions options;
  options.frames = 120;
  write_scene(*make_scene(SceneKind::ground, options), dir / "seq");
  const BoxSequence truth = read_otb_boxes(dir / "seq" / "groundtruth_rect.txt");
  fs::remove(dir / "seq" / "groundtruth_rect.txt");  // now a plain image folder

  const CliResult detect = run_cli("detect " + (dir / "seq").string() + " -o " + (dir / "d.csv").string());
  ASSERT_EQ(detect.exit_code, 0) << detect.output;
  EXPECT_GE(lines_of(dir / "d.csv").size(), 5u);  // header + the frames where the crate is seen moving

  // The scene's camera is rtm's default ground-plane geometry, so template resizing can be on.
  const CliResult r = run_cli("track " + (dir / "seq").string() + " -t rtm --set rtm.resize=true -n 60 -q -o " +
                              (dir / "r.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const BoxSequence boxes = read_otb_boxes(dir / "r.txt");
  ASSERT_EQ(boxes.size(), 60u);
  std::size_t first = 0;
  while (first < boxes.size() && !boxes[first]) ++first;
  ASSERT_LT(first, 30u) << "the detector found nothing in 30 frames";
  // From the start on, the track follows the object.
  std::size_t near = 0, counted = 0;
  for (std::size_t i = first; i < boxes.size(); ++i, ++counted) {
    if (boxes[i] && distance(boxes[i]->centre(), truth[i]->centre()) < 10.0) ++near;
  }
  EXPECT_GE(static_cast<double>(near) / static_cast<double>(counted), 0.9);
}

TEST(CliRobustness, TrackFromTheDetectorPrintsAndRecordsTheBoxItPicked) {
  const fs::path dir = fresh_dir("detector_box");
  SceneOptions options;
  options.frames = 40;
  write_scene(*make_scene(SceneKind::ground, options), dir / "seq");
  fs::remove(dir / "seq" / "groundtruth_rect.txt");  // a plain image folder: the detector picks the start
  const CliResult r = run_cli("track " + (dir / "seq").string() + " -t tm -o " + (dir / "r.txt").string() +
                              " --json " + (dir / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const BoxSequence boxes = read_otb_boxes(dir / "r.txt");
  std::size_t first = 0;
  while (first < boxes.size() && !boxes[first]) ++first;
  ASSERT_LT(first, boxes.size()) << "the detector found nothing";
  const Box& picked = *boxes[first];  // the first result line with a box is the start box
  const nlohmann::json j = json_of(dir / "s.json");
  EXPECT_EQ(j["init"], "detector");
  ASSERT_TRUE(j.contains("init_box")) << j.dump(2);
  EXPECT_EQ(j["init_box"]["frame"], first + 1);
  EXPECT_NEAR(j["init_box"]["x"].get<double>(), picked.x, 1e-3);
  EXPECT_NEAR(j["init_box"]["y"].get<double>(), picked.y, 1e-3);
  EXPECT_NEAR(j["init_box"]["width"].get<double>(), picked.width, 1e-3);
  EXPECT_NEAR(j["init_box"]["height"].get<double>(), picked.height, 1e-3);
  EXPECT_NE(r.output.find("  start      detector box "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("on frame " + std::to_string(first + 1) + "\n"), std::string::npos) << r.output;
}

TEST(CliRobustness, OneFrameSequence) {
  const fs::path dir = fresh_dir("one_frame");
  const CliResult r = run_cli("track 'synth:satellite?frames=1' -t tm -o " + (dir / "r.txt").string() + " --json " +
                              (dir / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines_of(dir / "r.txt").size(), 1u);
  EXPECT_EQ(json_of(dir / "s.json")["frames"], 1);
}

TEST(CliRobustness, NanAndInfinityInNumericInputsAreErrors) {
  for (const std::string& args : {std::string("track synth:satellite --box nan,1,10,10"),
                                  std::string("track synth:satellite --box 1,1,inf,10"),
                                  std::string("track synth:satellite -t tm --set tm.lost_below=nan"),
                                  std::string("track synth:satellite -t tm --set tm.lost_below=inf"),
                                  std::string("track 'synth:satellite?frames=nan'")}) {
    const CliResult r = run_cli(args);
    EXPECT_GE(r.exit_code, 1) << args << ": " << r.output;
    EXPECT_LT(r.exit_code, 128) << args << ": " << r.output;
    EXPECT_NE(r.output.find("error:"), std::string::npos) << args << ": " << r.output;
  }
  // Infinity in a ground-truth file makes that frame "no box", it is not a crash.
  const BoxSequence boxes = parse_otb_boxes("1,2,3,4\ninf,2,3,4\n1,2,nan,4\n", "gt");
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_TRUE(boxes[0].has_value());
  EXPECT_FALSE(boxes[1].has_value());
  EXPECT_FALSE(boxes[2].has_value());
}

// The 100 000-frame version is the soak (tests/soak, `make soak`).
TEST(CliRobustness, FiveThousandFrameStreamHasBoundedMemoryAndIsReproducible) { check_long_stream(5000, 16.0); }

}  // namespace
}  // namespace tmtrack::test
