// The CLI on faulty sequences, through the real binary: frames that change size, a truncated JPEG, grey frames in a
// colour sequence, an initial box on and across the border, a target that leaves the frame and returns. The
// sequences are drawn with OpenCV into a temporary folder.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_runner.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/io/track_csv.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

/// A textured 24×24 target, the same in every frame.
cv::Mat target_patch() {
  cv::Mat target(24, 24, CV_8UC3);
  cv::RNG(9).fill(target, cv::RNG::UNIFORM, 60, 255);
  cv::GaussianBlur(target, target, {0, 0}, 1.0);
  return target;
}

/// A dark, faintly textured background of `size`, the same in every frame.
cv::Mat background(cv::Size size) {
  cv::Mat frame(size, CV_8UC3);
  cv::RNG(5).fill(frame, cv::RNG::UNIFORM, 0, 40);
  cv::GaussianBlur(frame, frame, {0, 0}, 2.0);
  return frame;
}

/// `background(size)` with the target's top-left at `at` (clipped to the frame; nothing when it is outside).
cv::Mat frame_with_target(cv::Size size, cv::Point at) {
  cv::Mat frame = background(size);
  const cv::Mat target = target_patch();
  const cv::Rect where = cv::Rect(at, target.size()) & cv::Rect({0, 0}, size);
  if (!where.empty()) target(where - at).copyTo(frame(where));
  return frame;
}

std::string frame_name(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%04zu.jpg", i + 1);
  return name;
}

/// Writes `frames` as 0001.jpg, 0002.jpg, ... into a fresh folder (a plain image folder, no ground truth).
fs::path write_folder(const std::string& name, const std::vector<cv::Mat>& frames) {
  const fs::path dir = fresh_dir(name);
  fs::create_directories(dir / "img");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(cv::imwrite((dir / "img" / frame_name(i)).string(), frames[i], {cv::IMWRITE_JPEG_QUALITY, 95}));
  }
  return dir;
}

/// 8 frames 96×72, the target moving 2 px right per frame from (20, 30).
std::vector<cv::Mat> moving_target() {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 8; ++i) frames.push_back(frame_with_target({96, 72}, {20 + 2 * i, 30}));
  return frames;
}

std::vector<std::string> tracker_names() {
  std::vector<std::string> names;
  for (const auto& t : available_trackers()) names.emplace_back(t.name);
  return names;
}

TEST(CliFaults, FrameSizeChangeStopsWithAnErrorNamingTheFrameAndKeepsEarlierResults) {
  std::vector<cv::Mat> frames = moving_target();
  frames[4] = frame_with_target({120, 90}, {28, 30});  // frame 5 comes from another camera
  const fs::path dir = write_folder("size_change", frames);
  const CliResult r = run_cli("track " + (dir / "img").string() + " -t tm --box 20,30,24,24 -o " +
                              (dir / "r.txt").string() + " --csv " + (dir / "f.csv").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tmtrack: error: frame 5 (0005.jpg) is 120x90 but the sequence started with 96x72"),
            std::string::npos)
      << r.output;
  // The four frames before it are kept, complete, under the final names.
  const std::vector<std::string> results = lines_of(dir / "r.txt");
  ASSERT_EQ(results.size(), 4u);
  EXPECT_EQ(results[3], "27,31,24,24");  // tm is exact here: 20 + 2·3, 1-based
  EXPECT_EQ(lines_of(dir / "f.csv").size(), 5u);  // header + 4 frames
  EXPECT_FALSE(fs::exists(dir / "r.txt.partial"));
  EXPECT_FALSE(fs::exists(dir / "f.csv.partial"));
}

TEST(CliFaults, TruncatedJpegIsReportedByNameAndTheRunCarriesOn) {
  const fs::path dir = write_folder("truncated", moving_target());
  const fs::path cut = dir / "img" / "0003.jpg";
  fs::resize_file(cut, fs::file_size(cut) / 2);
  const CliResult r = run_cli("track " + (dir / "img").string() + " -t tm --box 20,30,24,24 -o " +
                              (dir / "r.txt").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 3 (0003.jpg): '" + cut.string() + "' is a truncated JPEG"),
            std::string::npos)
      << r.output;
  const std::vector<std::string> results = lines_of(dir / "r.txt");
  ASSERT_EQ(results.size(), 8u);
  EXPECT_EQ(results[2], "nan,nan,nan,nan");  // no box rather than a half-grey frame's guess
  EXPECT_EQ(results[3], "27,31,24,24");
  EXPECT_EQ(results[7], "35,31,24,24");

  // A truncated first frame: no track can start, the error names the file.
  fs::resize_file(dir / "img" / "0001.jpg", fs::file_size(dir / "img" / "0001.jpg") / 2);
  const CliResult first = run_cli("track " + (dir / "img").string() + " -t tm --box 20,30,24,24");
  EXPECT_EQ(first.exit_code, 1) << first.output;
  EXPECT_NE(first.output.find("tmtrack: error: cannot start: the first frame is unreadable"), std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("0001.jpg' is a truncated JPEG"), std::string::npos) << first.output;
}

TEST(CliFaults, DamagedJpegIsReportedByNameLibjpegStaysQuietAndTheRunCarriesOn) {
  const fs::path dir = write_folder("damaged", moving_target());
  const fs::path damaged = dir / "img" / "0003.jpg";
  {  // bits of 16 bytes flipped three quarters into the entropy-coded data (after the start-of-scan header), where
     // the target's texture is; no 0xFF byte made or lost: the length and the markers stay
    std::ifstream in(damaged, std::ios::binary);
    std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    in.close();
    std::size_t sos = 0;
    while (sos + 3 < bytes.size() && !(static_cast<unsigned char>(bytes[sos]) == 0xFF &&
                                       static_cast<unsigned char>(bytes[sos + 1]) == 0xDA)) {
      ++sos;
    }
    ASSERT_LT(sos + 3, bytes.size());
    const std::size_t data = sos + 2 + (static_cast<std::size_t>(static_cast<unsigned char>(bytes[sos + 2])) << 8 |
                                        static_cast<unsigned char>(bytes[sos + 3]));
    const std::size_t at = data + (bytes.size() - 2 - data) * 3 / 4;
    for (std::size_t i = at; i < at + 16; ++i) {
      const auto b = static_cast<unsigned char>(bytes[i]);
      const auto flipped = static_cast<unsigned char>(b ^ 0x55);
      if (b != 0xFF && flipped != 0xFF && static_cast<unsigned char>(bytes[i - 1]) != 0xFF) {
        bytes[i] = static_cast<char>(flipped);  // the stuffed 00 after an FF stays: no new marker
      }
    }
    std::ofstream(damaged, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  // OpenCV decodes it, libjpeg printing its warning to stderr: the damage is one libjpeg notices.
  testing::internal::CaptureStderr();
  ASSERT_FALSE(cv::imread(damaged.string()).empty());
  ASSERT_NE(testing::internal::GetCapturedStderr().find("Corrupt JPEG data"), std::string::npos);
  for (const std::string tracker : {"tm", "dtm"}) {
    const fs::path out = dir / (tracker + ".txt");
    const CliResult r = run_cli("track " + (dir / "img").string() + " -t " + tracker + " --box 20,30,24,24 -o " +
                                out.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const std::string warning =
        "frame 3 (0003.jpg): '" + damaged.string() + "' is a damaged JPEG (libjpeg: Corrupt JPEG data";
    EXPECT_NE(r.output.find(warning), std::string::npos) << r.output;
    // libjpeg's own line ("Corrupt JPEG data: ..." at the start of a line) is not printed: only tmtrack's warning.
    std::size_t libjpeg_lines = 0;
    for (std::size_t at = r.output.find("Corrupt JPEG data"); at != std::string::npos;
         at = r.output.find("Corrupt JPEG data", at + 1)) {
      if (at == 0 || r.output[at - 1] == '\n') ++libjpeg_lines;
    }
    EXPECT_EQ(libjpeg_lines, 0u) << r.output;
    const std::vector<std::string> results = lines_of(out);
    ASSERT_EQ(results.size(), 8u) << tracker;
    EXPECT_EQ(results[2], "nan,nan,nan,nan") << tracker;  // no box rather than a guess on a damaged frame
    if (tracker == "tm") {  // tm is exact here, and the frames after the damaged one are tracked as before it
      EXPECT_EQ(results[3], "27,31,24,24");
      EXPECT_EQ(results[7], "35,31,24,24");
    } else {  // dtm keeps the target on the frames after it (within a pixel of the truth, 1-based 35,31 at frame 8)
      for (std::size_t i : {3u, 7u}) {
        const BoxSequence boxes = read_otb_boxes(out);
        ASSERT_TRUE(boxes[i]) << "dtm frame " << i + 1;
        EXPECT_NEAR(boxes[i]->x, 20.0 + 2.0 * static_cast<double>(i), 1.0) << "dtm frame " << i + 1;
        EXPECT_NEAR(boxes[i]->y, 30.0, 1.0) << "dtm frame " << i + 1;
      }
    }
  }
}

TEST(CliFaults, GreyFramesInAColourSequence) {
  std::vector<cv::Mat> frames = moving_target();
  for (int i : {0, 3, 4}) cv::cvtColor(frames[i], frames[i], cv::COLOR_BGR2GRAY);  // written as 1-channel JPEGs
  const fs::path dir = write_folder("grey_in_colour", frames);
  ASSERT_EQ(cv::imread((dir / "img" / "0004.jpg").string(), cv::IMREAD_UNCHANGED).channels(), 1);
  for (const std::string& name : tracker_names()) {
    const fs::path out = dir / (name + ".txt");
    const CliResult r = run_cli("track " + (dir / "img").string() + " -t " + name + " --box 20,30,24,24 -q -o " +
                                out.string());
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << name << ": " << r.output;
    const BoxSequence boxes = read_otb_boxes(out);
    ASSERT_EQ(boxes.size(), 8u) << name;
    if (name == "tm" || name == "dtm" || name == "rtm") {  // tmtrack's own trackers follow the target throughout
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        ASSERT_TRUE(boxes[i].has_value()) << name << " frame " << i + 1;
        EXPECT_LT(distance(boxes[i]->centre(), Point{32.0 + 2.0 * static_cast<double>(i), 42.0}), 2.0)
            << name << " frame " << i + 1;
      }
    }
  }
}

TEST(CliFaults, InitialBoxOnTheBorderOrPartlyOutsideIsClippedForEveryTracker) {
  // The target sits against the top-left corner and moves right.
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 6; ++i) frames.push_back(frame_with_target({96, 72}, {2 * i, 0}));
  const fs::path dir = write_folder("border_box", frames);
  struct Case {
    std::string box;         // 0-based, as given on the command line
    std::string first_line;  // the first result line: the box clipped to the frame, 1-based
  };
  for (const Case& c : {Case{"0,0,24,24", "1,1,24,24"}, Case{"-8,-4,32,28", "1,1,24,24"},
                        Case{"80,60,40,40", "81,61,16,12"}}) {
    for (const std::string& name : tracker_names()) {
      const fs::path out = dir / (name + ".txt");
      const CliResult r = run_cli("track " + (dir / "img").string() + " -t " + name + " --box " + c.box + " -q -o " +
                                  out.string());
      ASSERT_EQ(r.exit_code, 0) << name << " --box " << c.box << ": " << r.output;
      const std::vector<std::string> lines = lines_of(out);
      ASSERT_EQ(lines.size(), 6u) << name << " --box " << c.box;
      EXPECT_EQ(lines[0], c.first_line) << name << " --box " << c.box;
      EXPECT_NO_THROW(read_otb_boxes(out)) << name << " --box " << c.box;
    }
  }
  // tm keeps the clipped template and follows the target along the top border.
  const CliResult r = run_cli("track " + (dir / "img").string() + " -t tm --box -8,-4,32,28 -q -o " +
                              (dir / "tm.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines_of(dir / "tm.txt")[5], "11,1,24,24");
}

/// The target's top-left in frame `i` (0-based) of a 200×120 sequence: it moves right 8 px per frame from x = 40,
/// leaves the frame (completely outside for i = 20..34), and comes back left 8 px per frame from i = 32; it is
/// completely inside again from i = 37 and reaches the left border (x = 0) in the last frame.
constexpr int kFrames = 60;
cv::Point leave_and_return(int i) {
  const int x = i <= 23 ? 40 + 8 * i : i <= 31 ? 224 : 224 - 8 * (i - 31);
  return {x, 48};
}
bool fully_outside(int i) { return leave_and_return(i).x >= 200; }

TEST(CliFaults, TargetLeavesTheFrameAndReturns) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < kFrames; ++i) frames.push_back(frame_with_target({200, 120}, leave_and_return(i)));
  const fs::path dir = write_folder("leave_return", frames);

  // Every tracker survives and writes a line per frame.
  for (const std::string& name : tracker_names()) {
    const fs::path out = dir / (name + ".txt");
    const CliResult r = run_cli("track " + (dir / "img").string() + " -t " + name + " --box 40,48,24,24 -q -o " +
                                out.string());
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
    EXPECT_EQ(lines_of(out).size(), static_cast<std::size_t>(kFrames)) << name;
    EXPECT_NO_THROW(read_otb_boxes(out)) << name;
  }

  // dtm says the target is gone while it is outside, and has it again once it is back.
  const CliResult r = run_cli("track " + (dir / "img").string() + " -t dtm --box 40,48,24,24 -q --csv " +
                              (dir / "dtm.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<TrackCsvRow> rows = read_track_csv(dir / "dtm.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kFrames));
  int outside = 0;
  for (int i = 0; i < kFrames; ++i) {
    const TrackCsvRow& row = rows[static_cast<std::size_t>(i)];
    if (fully_outside(i)) {
      ++outside;
      EXPECT_TRUE(row.status == Status::lost || row.status == Status::coasting)
          << "frame " << i + 1 << ": " << to_string(row.status);
    }
  }
  EXPECT_GE(outside, 8);
  // Completely inside again from i = 37: three frames later dtm is on it.
  for (int i = 40; i < kFrames; ++i) {
    const TrackCsvRow& row = rows[static_cast<std::size_t>(i)];
    EXPECT_TRUE(row.status == Status::tracking || row.status == Status::reacquired)
        << "frame " << i + 1 << ": " << to_string(row.status);
    ASSERT_TRUE(row.box.has_value()) << "frame " << i + 1;
    const Point truth{leave_and_return(i).x + 12.0, 60.0};
    EXPECT_LT(distance(row.box->centre(), truth), 3.0) << "frame " << i + 1;
  }
}

}  // namespace
}  // namespace tmtrack::test
