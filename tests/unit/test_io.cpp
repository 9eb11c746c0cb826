#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/sections.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/io/sequence.hpp"

namespace tmtrack {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tmtrack_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(OtbBoxes, ParsesCommasTabsSpacesAndConvertsToZeroBased) {
  const BoxSequence boxes = parse_otb_boxes("1,2,3,4\n5\t6\t7\t8\n9 10 11 12\r\nNaN,NaN,NaN,NaN\n\n", "gt");
  ASSERT_EQ(boxes.size(), 4u);
  EXPECT_EQ(*boxes[0], (Box{0, 1, 3, 4}));
  EXPECT_EQ(*boxes[1], (Box{4, 5, 7, 8}));
  EXPECT_EQ(*boxes[2], (Box{8, 9, 11, 12}));
  EXPECT_FALSE(boxes[3].has_value());
}

TEST(OtbBoxes, MalformedLineIsNamed) {
  EXPECT_NE(error_of([] { parse_otb_boxes("1,2,3,4\n1,2,x,4\n", "gt.txt"); }).find("gt.txt:2"), std::string::npos);
  EXPECT_NE(error_of([] { parse_otb_boxes("1,2,3\n", "gt.txt"); }).find("gt.txt:1: expected 4 values"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_otb_boxes("1,2,3,4\n\n1,2,3,4\n", "gt.txt"); }).find("gt.txt:2"), std::string::npos);
}

TEST(OtbBoxes, FormatRoundTripsAndWritesNan) {
  EXPECT_EQ(format_otb_box(Box{0, 1, 3, 4}), "1,2,3,4");
  EXPECT_EQ(format_otb_box(Box{0.5, 1.25, 3, 4}), "1.5,2.25,3,4");
  EXPECT_EQ(format_otb_box(std::nullopt), "nan,nan,nan,nan");
  // A valid box too small for four decimals keeps its size (found by fuzz_otb: it came back as a 0-width box).
  const Box tiny{0.3298, 1.0, 8.863e-100, 9.0};
  const BoxSequence tiny_back = parse_otb_boxes(format_otb_box(tiny) + "\n", "roundtrip");
  ASSERT_EQ(tiny_back.size(), 1u);
  ASSERT_TRUE(tiny_back[0].has_value());
  EXPECT_DOUBLE_EQ(tiny_back[0]->width, 8.863e-100);
  const BoxSequence boxes = {Box{10, 20, 30, 40}, std::nullopt, Box{1.5, 2.5, 3.5, 4.5}};
  const BoxSequence back = parse_otb_boxes(format_otb_boxes(boxes), "roundtrip");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(*back[0], *boxes[0]);
  EXPECT_FALSE(back[1].has_value());
  EXPECT_EQ(*back[2], *boxes[2]);
}

TEST(Files, AtomicWriteLeavesNoPartialFile) {
  const fs::path dir = fresh_dir("atomic");
  write_file_atomic(dir / "sub" / "a.txt", "hello\n");
  EXPECT_EQ(read_text_file(dir / "sub" / "a.txt"), "hello\n");
  std::vector<std::string> names;  // the file alone: no temporary left beside it
  for (const auto& e : fs::directory_iterator(dir / "sub")) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"a.txt"});
  EXPECT_NE(error_of([&] { write_file_atomic(dir / "sub", "x"); }).find("cannot write"), std::string::npos);
}

TEST(Files, StreamingFileKeepsLinesUntilCommit) {
  const fs::path dir = fresh_dir("stream");
  {
    StreamingFile f(dir / "r.txt");
    f.write("1,2,3,4\n");
    EXPECT_EQ(read_text_file(dir / "r.txt.partial"), "1,2,3,4\n");  // every line is on disk already
    EXPECT_FALSE(fs::exists(dir / "r.txt"));
  }
  EXPECT_EQ(read_text_file(dir / "r.txt"), "1,2,3,4\n");
}

TEST(Config, ParsesSectionsAndTracker) {
  const Config c = parse_config("tracker: kcf\nkcf:\n  sigma: 0.3\n  resize: false\n", "c.yaml");
  EXPECT_EQ(c.tracker.value_or(""), "kcf");
  EXPECT_EQ(c.section("kcf").at("sigma"), "0.3");
  EXPECT_EQ(c.section("kcf").at("resize"), "false");
  EXPECT_TRUE(c.section("csrt").empty());
}

TEST(Config, ErrorsNameFileAndLine) {
  EXPECT_NE(error_of([] { parse_config("kcf:\n  sigma: [1, 2]\n", "c.yaml"); }).find("c.yaml:2"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("kcf: 3\n", "c.yaml"); }).find("section 'kcf'"), std::string::npos);
  EXPECT_NE(error_of([] { parse_config("kcf: {sigma: 1\n", "c.yaml"); }).find("not valid YAML"), std::string::npos);
}

TEST(Config, ComplexKeysAreErrorsNotCrashes) {
  // Found by fuzz_config: a YAML complex key ("? ...") is a map, not a name.
  EXPECT_NE(error_of([] { parse_config("tm:\n  method: x\n? lost_below: 0.2\n", "c.yaml"); }).find("plain names"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_config("tm:\n  ? [a, b]\n  : 1\n", "c.yaml"); }).find("plain names"),
            std::string::npos);
}

TEST(Config, SetAssignments) {
  Config c;
  c.set("dtm.window_scale=2.5");
  EXPECT_EQ(c.section("dtm").at("window_scale"), "2.5");
  EXPECT_EQ(c.origin("dtm.window_scale"), "--set 'dtm.window_scale=2.5'");
  EXPECT_NE(error_of([&] { c.set("window_scale=2.5"); }).find("section.field=value"), std::string::npos);
}

// The example the error gives is one a user can copy: a field that exists, with a valid value (it used to be
// dtm.w1=0.6, which does not exist).
TEST(Config, SetErrorsExampleIsARealParameter) {
  Config c;
  const std::string message = error_of([&] { c.set("dtm.window_scale"); });
  const auto at = message.find("e.g. ");
  ASSERT_NE(at, std::string::npos) << message;
  const std::string example = message.substr(at + 5, message.find_first_of(";) ", at + 5) - at - 5);
  Config e;
  e.set(example);
  ASSERT_EQ(e.sections.size(), 1u) << example;
  const auto& [section, fields] = *e.sections.begin();
  EXPECT_NO_THROW((void)section_params(section, fields)) << example;
}

TEST(Config, OriginsNameFileLineAndColumn) {
  const Config c = parse_config("tracker: dtm\ndtm:\n  window_scale: 2\nnosuch:\n", "c.yaml");
  EXPECT_EQ(c.origin("tracker"), "c.yaml:1:1");
  EXPECT_EQ(c.origin("dtm"), "c.yaml:2:1");
  EXPECT_EQ(c.origin("dtm.window_scale"), "c.yaml:3:3");
  EXPECT_EQ(c.origin("nosuch"), "c.yaml:4:1");  // an empty section is kept, so a misspelt one is found
  EXPECT_EQ(c.sections.count("nosuch"), 1u);
  EXPECT_EQ(c.origin("rtm"), "");
}

TEST(Sequence, OtbFolderWithGroundTruthAndNaturalOrder) {
  const fs::path dir = fresh_dir("otb");
  fs::create_directories(dir / "img");
  const cv::Mat img(20, 30, CV_8UC3, cv::Scalar(10, 20, 30));
  for (const char* name : {"2.png", "10.png", "1.png"}) cv::imwrite((dir / "img" / name).string(), img);
  std::ofstream(dir / "groundtruth_rect.txt") << "1,1,5,5\n2,2,5,5\n3,3,5,5\n";
  Sequence seq = open_sequence(dir.string());
  EXPECT_EQ(seq.kind, SourceKind::otb_folder);
  ASSERT_EQ(seq.groundtruth.size(), 3u);
  EXPECT_EQ(*seq.groundtruth[0], (Box{0, 0, 5, 5}));
  EXPECT_EQ(seq.frames->frame_count().value_or(0), 3u);
  std::vector<std::string> names;
  while (auto f = seq.frames->next()) names.push_back(f->name);
  EXPECT_EQ(names, (std::vector<std::string>{"1.png", "2.png", "10.png"}));
}

TEST(Sequence, UnreadableFrameIsReportedAndTheStreamGoesOn) {
  const fs::path dir = fresh_dir("corrupt");
  const cv::Mat img(20, 30, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite((dir / "0001.jpg").string(), img);
  std::ofstream(dir / "0002.jpg") << "not a jpeg";
  cv::imwrite((dir / "0003.jpg").string(), img);
  Sequence seq = open_sequence(dir.string());
  EXPECT_EQ(seq.kind, SourceKind::image_folder);
  std::vector<bool> readable;
  while (auto f = seq.frames->next()) readable.push_back(!f->image.empty());
  EXPECT_EQ(readable, (std::vector<bool>{true, false, true}));
}

TEST(Sequence, VideoFileAndTruncatedVideo) {
  const fs::path dir = fresh_dir("video");
  const fs::path video = dir / "clip.avi";
  {
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, {160, 120});
    ASSERT_TRUE(writer.isOpened());
    cv::RNG rng(1);
    for (int i = 0; i < 40; ++i) {
      cv::Mat frame(120, 160, CV_8UC3);
      rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
      writer.write(frame);
    }
  }
  std::size_t frames = 0;
  {
    Sequence seq = open_sequence(video.string());
    EXPECT_EQ(seq.kind, SourceKind::video_file);
    while (auto f = seq.frames->next()) {
      EXPECT_EQ(f->image.size(), cv::Size(160, 120));
      ++frames;
    }
  }
  EXPECT_EQ(frames, 40u);
  // Cut the file in half: the frames before the cut are read, then the stream ends cleanly.
  fs::resize_file(video, fs::file_size(video) / 2);
  std::size_t truncated = 0;
  Sequence seq = open_sequence(video.string());
  while (auto f = seq.frames->next()) ++truncated;
  EXPECT_GT(truncated, 0u);
  EXPECT_LT(truncated, 40u);
}

TEST(Sequence, MissingAndEmptySourcesAreErrors) {
  EXPECT_NE(error_of([] { open_sequence("/nonexistent/path/xyz"); }).find("does not exist"), std::string::npos);
  const fs::path dir = fresh_dir("empty");
  EXPECT_NE(error_of([&] { open_sequence(dir.string()); }).find("holds no image frames"), std::string::npos);
  std::ofstream(dir / "clip.avi") << "garbage";
  EXPECT_NE(error_of([&] { open_sequence((dir / "clip.avi").string()); }).find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace tmtrack
