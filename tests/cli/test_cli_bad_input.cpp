// The CLI on bad input: a one-line error naming the problem and the path or value, an exit code in 1..127, and
// no crash. Each case runs the real binary.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_runner.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

/// A small OTB folder: 6 frames 96×72 of a textured square moving right, ground truth 1-based.
fs::path make_otb(const std::string& name, const std::string& groundtruth = "") {
  const fs::path dir = fresh_dir(name);
  fs::create_directories(dir / "img");
  std::string gt;
  for (int i = 0; i < 6; ++i) {
    cv::Mat frame(72, 96, CV_8UC3);
    cv::RNG rng(5);
    rng.fill(frame, cv::RNG::UNIFORM, 0, 90);
    cv::Mat target(16, 16, CV_8UC3);
    cv::RNG(9).fill(target, cv::RNG::UNIFORM, 120, 255);
    target.copyTo(frame(cv::Rect(20 + 2 * i, 30, 16, 16)));
    char file[32];
    std::snprintf(file, sizeof file, "%04d.jpg", i + 1);
    cv::imwrite((dir / "img" / file).string(), frame);
    gt += std::to_string(21 + 2 * i) + ",31,16,16\n";
  }
  std::ofstream(dir / "groundtruth_rect.txt") << (groundtruth.empty() ? gt : groundtruth);
  return dir;
}

void expect_clean_failure(const CliResult& r, const std::string& needle) {
  EXPECT_GE(r.exit_code, 1) << r.output;
  EXPECT_LT(r.exit_code, 128) << r.output;
  EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
}

TEST(CliBadInput, GoodRunSucceeds) {
  const fs::path dir = make_otb("good");
  const CliResult r = run_cli("track " + dir.string() + " -t tm -o " + (dir / "r.txt").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("precision@20 1.000"), std::string::npos) << r.output;
}

TEST(CliBadInput, MissingSource) {
  expect_clean_failure(run_cli("track /no/such/folder"), "/no/such/folder");
}

TEST(CliBadInput, FolderWithoutFrames) {
  const fs::path dir = fresh_dir("noframes");
  expect_clean_failure(run_cli("track " + dir.string() + " --box 1,1,5,5"), "no image frames");
}

TEST(CliBadInput, UnreadableFrameMidSequenceIsSkippedWithAWarning) {
  const fs::path dir = make_otb("corrupt");
  std::ofstream(dir / "img" / "0003.jpg", std::ios::trunc) << "this is not a jpeg";
  const CliResult r = run_cli("track " + dir.string() + " -t tm -o " + (dir / "r.txt").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 3 (0003.jpg)"), std::string::npos) << r.output;
  std::ifstream in(dir / "r.txt");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[2], "nan,nan,nan,nan");
  EXPECT_EQ(lines[3], "27,31,16,16");
}

TEST(CliBadInput, MalformedGroundTruthNamesTheLine) {
  const fs::path dir = make_otb("badgt", "21,31,16,16\n23,31,16,16\n25;x;16;16\n");
  expect_clean_failure(run_cli("track " + dir.string()), "groundtruth_rect.txt:3");
}

TEST(CliBadInput, EmptyNegativeOrOutsideBox) {
  const fs::path dir = make_otb("badbox");
  expect_clean_failure(run_cli("track " + dir.string() + " --box 10,10,0,5"), "positive width");
  expect_clean_failure(run_cli("track " + dir.string() + " --box 10,10,-5,5"), "positive width");
  expect_clean_failure(run_cli("track " + dir.string() + " --box 500,10,5,5"), "outside");
  expect_clean_failure(run_cli("track " + dir.string() + " --box 1,2,3"), "x,y,w,h");
}

TEST(CliBadInput, TemplateLargerThanFrame) {
  const fs::path dir = make_otb("bigbox");
  expect_clean_failure(run_cli("track " + dir.string() + " --box 0,0,200,50"), "larger than the 96x72 frame");
}

TEST(CliBadInput, UnknownTracker) {
  const fs::path dir = make_otb("unknown");
  expect_clean_failure(run_cli("track " + dir.string() + " -t fancy"), "unknown tracker 'fancy'");
}

TEST(CliBadInput, InvalidParameterValue) {
  const fs::path dir = make_otb("badparam");
  expect_clean_failure(run_cli("track " + dir.string() + " -t kcf --set kcf.sigma=-2"), "kcf.sigma must be > 0");
  expect_clean_failure(run_cli("track " + dir.string() + " -t kcf --set kcf.sigmaa=2"), "unknown parameter");
  std::ofstream(dir / "bad.yaml") << "kcf:\n  sigma: abc\n";
  expect_clean_failure(run_cli("track " + dir.string() + " -t kcf -c " + (dir / "bad.yaml").string()),
                       "kcf.sigma must be a finite number");
}

TEST(CliBadInput, UnwritableOutput) {
  const fs::path dir = make_otb("unwritable");
  std::ofstream(dir / "afile") << "x";
  expect_clean_failure(run_cli("track " + dir.string() + " -o " + (dir / "afile" / "r.txt").string()),
                       "cannot write");
  expect_clean_failure(run_cli("track " + dir.string() + " --json " + dir.string()), "it is a folder");
}

TEST(CliBadInput, MalformedBoxIsAUsageErrorNamingTheForm) {
  const fs::path dir = make_otb("malformed_box");
  for (const std::string box : {"1,2,3", "a,b,c,d", "1,2,3,4,5", "1;2;3;4"}) {
    const CliResult r = run_cli("track " + dir.string() + " -t tm --box '" + box + "'");
    EXPECT_EQ(r.exit_code, 2) << box << ": " << r.output;  // a wrong command line, as in the README
    EXPECT_NE(r.output.find("error: --box '" + box + "' must be four numbers x,y,w,h"), std::string::npos)
        << r.output;
  }
}

TEST(CliBadInput, SetOfAnUnknownSectionIsAnErrorNamingTheSections) {
  const fs::path dir = make_otb("unknown_section");
  for (const std::string& command :
       {"track " + dir.string() + " -t tm -q", std::string("servo -q --out ") + dir.string(),
        std::string("rover follow -q --perception truth --out ") + dir.string(), "detect " + dir.string()}) {
    const CliResult r = run_cli(command + " --set nosuchsec.x=1");
    EXPECT_EQ(r.exit_code, 1) << command << ": " << r.output;
    EXPECT_NE(r.output.find("error: --set 'nosuchsec.x=1': unknown section 'nosuchsec'; the sections are "),
              std::string::npos)
        << command << ": " << r.output;
    for (const char* section : {"dtm", "rtm", "kcf", "detector", "servo", "pd", "rover", "ground"}) {
      EXPECT_NE(r.output.find(section), std::string::npos) << section << " in: " << r.output;
    }
  }
}

TEST(CliBadInput, SetOfASectionTheCommandDoesNotReadIsAWarning) {
  const fs::path dir = make_otb("unused_section");
  const CliResult r = run_cli("track " + dir.string() + " --tracker dtm -q --set rtm.colour=false");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[warning] --set 'rtm.colour=false': this command does not read section 'rtm'"),
            std::string::npos)
      << r.output;
  const CliResult used = run_cli("track " + dir.string() + " --tracker rtm -q --set rtm.colour=false");
  EXPECT_EQ(used.exit_code, 0) << used.output;
  EXPECT_EQ(used.output.find("does not read"), std::string::npos) << used.output;
}

// A --config file follows the rule of --set: an unknown section or field is an error, here naming the file, line
// and column; a bad value too. These were silently ignored (exit 0) before.
TEST(CliBadInput, ConfigFileUnknownSectionIsAnErrorNamingFileAndLine) {
  const fs::path dir = make_otb("config_unknown_section");
  const fs::path cfg = dir / "c.yaml";
  std::ofstream(cfg) << "dtm:\n  window_scale: 2\nnosuchsec: {x: 1}\n";
  for (const std::string& command :
       {"track " + dir.string() + " -t dtm -q", std::string("servo -q --out ") + (dir / "o").string(),
        std::string("rover follow -q --perception truth --out ") + (dir / "o").string(), "detect " + dir.string()}) {
    const CliResult r = run_cli(command + " -c " + cfg.string());
    EXPECT_EQ(r.exit_code, 1) << command << ": " << r.output;
    EXPECT_NE(r.output.find("error: " + cfg.string() + ":3:1: unknown section 'nosuchsec'; the sections are dtm,"),
              std::string::npos)
        << command << ": " << r.output;
  }
}

TEST(CliBadInput, ConfigFileUnknownFieldIsAnErrorAlsoInASectionTheCommandDoesNotRead) {
  const fs::path dir = make_otb("config_unknown_field");
  const fs::path cfg = dir / "c.yaml";
  std::ofstream(cfg) << "# rtm is not read with --tracker dtm, but its typo is still a typo\nrtm:\n  nosuch: 1\n";
  const CliResult r = run_cli("track " + dir.string() + " -t dtm -q -c " + cfg.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: " + cfg.string() + ":3:3: unknown parameter 'rtm.nosuch'; known parameters of rtm:"),
            std::string::npos)
      << r.output;
  // The same typo through --set: the same rule, the same message, naming the option.
  const CliResult set = run_cli("track " + dir.string() + " -t dtm -q --set rtm.nosuch=1");
  EXPECT_EQ(set.exit_code, 1) << set.output;
  EXPECT_NE(set.output.find("error: --set 'rtm.nosuch=1': unknown parameter 'rtm.nosuch'"), std::string::npos)
      << set.output;
  // A tracker name that does not exist.
  std::ofstream(cfg, std::ios::trunc) << "tracker: fancy\n";
  const CliResult tracker = run_cli("track " + dir.string() + " -q -c " + cfg.string());
  EXPECT_EQ(tracker.exit_code, 1) << tracker.output;
  EXPECT_NE(tracker.output.find("error: " + cfg.string() + ":1:1: unknown tracker 'fancy'"), std::string::npos)
      << tracker.output;
}

TEST(CliBadInput, ConfigFileSectionTheCommandDoesNotReadIsAWarningNamingTheLine) {
  const fs::path dir = make_otb("config_unused_section");
  const fs::path cfg = dir / "c.yaml";
  std::ofstream(cfg) << "dtm:\n  window_scale: 2.5\nrtm:\n  colour: false\n";
  const CliResult r = run_cli("track " + dir.string() + " -t dtm -q -c " + cfg.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[warning] " + cfg.string() + ":3:1: this command does not read section 'rtm'"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("section 'dtm'"), std::string::npos) << r.output;
}

TEST(CliBadInput, ConfigFileBadValueNamesFileAndLine) {
  const fs::path dir = make_otb("config_bad_value");
  const fs::path cfg = dir / "c.yaml";
  std::ofstream(cfg) << "kcf:\n  detect_thresh: 0.4\n  sigma: -2\n";
  const CliResult r = run_cli("track " + dir.string() + " -t kcf -q -c " + cfg.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: " + cfg.string() + ":3:3: kcf.sigma must be > 0, got -2"), std::string::npos)
      << r.output;
  // Also in a section this command does not read (csrt with --tracker kcf).
  std::ofstream(cfg, std::ios::trunc) << "csrt:\n  filter_lr: abc\n";
  const CliResult unread = run_cli("track " + dir.string() + " -t kcf -q -c " + cfg.string());
  EXPECT_EQ(unread.exit_code, 1) << unread.output;
  EXPECT_NE(unread.output.find("error: " + cfg.string() + ":2:3: parameter csrt.filter_lr must be a finite number"),
            std::string::npos)
      << unread.output;
}

TEST(CliBadInput, IntegerOutOfRangeSaysTheRange) {
  const fs::path dir = make_otb("int_range");
  const CliResult r = run_cli("track " + dir.string() + " -t dtm -q --set dtm.max_coasting_frames=99999999999");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("parameter dtm.max_coasting_frames must be an integer >= 0 (0 = no limit), got '99999999999'"),
            std::string::npos)
      << r.output;
}

// A box given in fractions of the frame is not "outside the frame": the message says what the rule is.
TEST(CliBadInput, BoxSmallerThanAPixelSaysBoxesAreInPixels) {
  const fs::path dir = make_otb("fraction_box");
  const CliResult r = run_cli("track " + dir.string() + " -t tm -q --box 0.5,0.5,0.2,0.2");
  EXPECT_EQ(r.exit_code, 2) << r.output;  // a wrong command line
  EXPECT_NE(r.output.find("error: --box '0.5,0.5,0.2,0.2': the width and height are 0.2 and 0.2 pixels; x,y,w,h are "
                          "in pixels (0-based, not fractions of the frame) and w and h must be at least 1"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("outside"), std::string::npos) << r.output;
}

TEST(CliBadInput, BoxWithSpacesIsAccepted) {
  const fs::path dir = make_otb("spaced_box");
  const CliResult r = run_cli("track " + dir.string() + " -t tm -q --box '20, 30, 16, 16' -o " +
                              (dir / "r.txt").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto lines = lines_of(dir / "r.txt");
  ASSERT_EQ(lines.size(), 6u) << r.output;
  EXPECT_EQ(lines[0], "21,31,16,16");  // the box as given, 1-based
}

// Nothing to track: an error that says what to pass, not a summary of zeros with exit 0.
TEST(CliBadInput, TrackWithoutBoxOrDetectionIsAnError) {
  const fs::path dir = fresh_dir("no_track");
  cv::Mat frame(72, 96, CV_8UC3);
  cv::RNG(5).fill(frame, cv::RNG::UNIFORM, 0, 255);
  for (int i = 1; i <= 6; ++i) cv::imwrite((dir / (std::to_string(i) + ".png")).string(), frame);  // nothing moves
  const CliResult r = run_cli("track " + dir.string() + " -t tm -o " + (dir / "r.txt").string() + " --json " +
                              (dir / "s.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: no track started: no --box, no ground truth, and the detector found no moving "
                          "object in 6 frames"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--box x,y,w,h"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--set detector.min_area="), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("status     tracking 0"), std::string::npos) << r.output;  // no summary of zeros
  EXPECT_EQ(lines_of(dir / "r.txt").size(), 6u);  // the results keep a line per frame, as after any error
  EXPECT_FALSE(fs::exists(dir / "s.json"));
}

// --out of servo and rover where no folder can be made: the CLI's message, not a raw "filesystem error".
TEST(CliBadInput, UnwritableOutFolderOfServoAndRover) {
  const fs::path dir = fresh_dir("unwritable_out");
  std::ofstream(dir / "afile") << "x";
  for (const std::string command : {"servo -q", "rover follow -q --perception truth"}) {
    const CliResult r = run_cli(command + " --out " + (dir / "afile" / "out").string());
    EXPECT_EQ(r.exit_code, 1) << command << ": " << r.output;
    EXPECT_NE(r.output.find("error: cannot create the folder --out '" + (dir / "afile" / "out").string() +
                            "': Not a directory; choose a folder you can write"),
              std::string::npos)
        << command << ": " << r.output;
    EXPECT_EQ(r.output.find("filesystem error"), std::string::npos) << r.output;
    const CliResult file = run_cli(command + " --out " + (dir / "afile").string());
    EXPECT_EQ(file.exit_code, 1) << command << ": " << file.output;
    EXPECT_NE(file.output.find("error: --out '" + (dir / "afile").string() + "' is a file, not a folder"),
              std::string::npos)
        << command << ": " << file.output;
  }
  fs::remove_all(dir);
}

TEST(CliBadInput, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run_cli("track").exit_code, 2);
  EXPECT_EQ(run_cli("frobnicate").exit_code, 2);
  EXPECT_EQ(run_cli("track --help").exit_code, 0);
}

}  // namespace
}  // namespace tmtrack::test

namespace tmtrack::test {
namespace {

/// The first `bytes` bytes of `from`, written to `to` (a file cut short, as a copy interrupted mid-way).
void write_prefix(const fs::path& from, const fs::path& to, std::size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string data(bytes, '\0');
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  std::ofstream(to, std::ios::binary).write(data.data(), in.gcount());
}

TEST(CliBadInput, LibraryMessagesStayOffStderrUnlessVerbose) {
  const fs::path dir = fresh_dir("library_noise");
  for (const char* name : {"v.mp4", "v.avi"}) {
    const CliResult r = run_cli("track 'synth:satellite?frames=30&size=320x240' -t tm -q --video " +
                                (dir / name).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  // An .mp4 cut before its index (FFmpeg: "moov atom not found") and an .avi cut mid-frame (FFmpeg's MJPEG decoder:
  // "overread"): tmtrack's own message only.
  write_prefix(dir / "v.mp4", dir / "cut.mp4", 2000);
  write_prefix(dir / "v.avi", dir / "cut.avi", static_cast<std::size_t>(fs::file_size(dir / "v.avi") / 2));
  const CliResult mp4 = run_cli("track " + (dir / "cut.mp4").string() + " -t tm -q");
  EXPECT_EQ(mp4.exit_code, 1) << mp4.output;
  EXPECT_EQ(mp4.output, "tmtrack: error: cannot open '" + (dir / "cut.mp4").string() +
                            "' as a video; give a video file OpenCV can read, or a folder of frames\n");
  const CliResult avi = run_cli("track " + (dir / "cut.avi").string() + " -t tm -q --box 10,10,30,30");
  EXPECT_EQ(avi.exit_code, 0) << avi.output;  // a truncated video ends at its last decodable frame
  EXPECT_EQ(avi.output, "") << avi.output;
  // With -v the libraries speak again (what the test above would have seen without the change).
  const CliResult verbose = run_cli("track " + (dir / "cut.mp4").string() + " -t tm -q -v");
  EXPECT_NE(verbose.output.find("moov atom not found"), std::string::npos) << verbose.output;
}

}  // namespace
}  // namespace tmtrack::test
