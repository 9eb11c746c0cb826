// The library under faults: a JPEG cut short or damaged in a folder, a frame size change inside a run, and every
// tracker of the factory fed frames of another size and mixed channel counts (the cases fuzz_update explores at
// random).
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/jpeg.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/track/run.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {
namespace fs = std::filesystem;

/// A dark frame of `size` with a bright textured 24×24 square at `at`.
cv::Mat scene(cv::Point at, cv::Size size = {120, 90}) {
  cv::Mat frame(size, CV_8UC3);
  cv::RNG(3).fill(frame, cv::RNG::UNIFORM, 0, 60);
  cv::Mat target(24, 24, CV_8UC3);
  cv::RNG(11).fill(target, cv::RNG::UNIFORM, 100, 255);
  const cv::Rect where = cv::Rect(at, target.size()) & cv::Rect({0, 0}, size);
  if (!where.empty()) target(where - at).copyTo(frame(where));
  return frame;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tmtrack_faults_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Frames from a list of images, named "frame N".
class Frames final : public FrameSource {
 public:
  explicit Frames(std::vector<cv::Mat> images) : images_(std::move(images)) {}
  std::optional<Frame> next() override {
    if (i_ == images_.size()) return std::nullopt;
    Frame f;
    f.index = i_;
    f.name = "frame " + std::to_string(i_ + 1);
    f.image = images_[i_++];
    return f;
  }
  std::optional<std::size_t> frame_count() const override { return images_.size(); }

 private:
  std::vector<cv::Mat> images_;
  std::size_t i_ = 0;
};

TEST(Faults, TruncatedJpegComesBackAsAnUnreadableFrameNamingTheFile) {
  const fs::path dir = fresh_dir("truncated_jpeg");
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(cv::imwrite((dir / ("f" + std::to_string(i) + ".jpg")).string(), scene({20 + 4 * i, 30})));
  }
  const fs::path cut = dir / "f1.jpg";
  fs::resize_file(cut, fs::file_size(cut) / 2);
  // OpenCV alone decodes it, with the lost half grey: the frame would reach the tracker silently wrong.
  ASSERT_FALSE(cv::imread(cut.string()).empty());

  Sequence seq = open_sequence(dir.string());
  const std::optional<Frame> first = seq.frames->next();
  const std::optional<Frame> second = seq.frames->next();
  const std::optional<Frame> third = seq.frames->next();
  ASSERT_TRUE(first && second && third);
  EXPECT_FALSE(first->image.empty());
  EXPECT_TRUE(first->error.empty());
  EXPECT_TRUE(second->image.empty());
  EXPECT_EQ(second->error, "'" + cut.string() + "' is a truncated JPEG (its data stops before the end-of-image marker)");
  EXPECT_FALSE(third->image.empty());
  EXPECT_FALSE(seq.frames->next().has_value());
}

std::vector<std::uint8_t> file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// Flips bits of 8 bytes in the middle of the entropy-coded data of the JPEG `path` (between the start-of-scan header
/// and the end-of-image marker), as a bad sector or a broken transfer does, leaving every 0xFF byte and making none
/// nor the byte after one (a new marker is an error libjpeg stops at, reported before too): the file keeps its
/// length and its markers, and libjpeg decodes it with a warning.
void flip_bytes_mid_scan(const fs::path& path) {
  std::vector<std::uint8_t> bytes = file_bytes(path);
  std::size_t sos = 0;
  for (std::size_t i = 2; i + 1 < bytes.size(); ++i) {
    if (bytes[i] == 0xFF && bytes[i + 1] == 0xDA) {
      sos = i;
      break;
    }
  }
  ASSERT_GT(sos, 0u) << path;
  const std::size_t data = sos + 2 + (std::size_t{bytes[sos + 2]} << 8 | bytes[sos + 3]);
  const std::size_t middle = (data + bytes.size() - 2) / 2;
  ASSERT_LT(middle + 8, bytes.size() - 2) << path;
  for (std::size_t i = middle; i < middle + 8; ++i) {
    const auto flipped = static_cast<std::uint8_t>(bytes[i] ^ 0x55);
    if (bytes[i] != 0xFF && flipped != 0xFF && bytes[i - 1] != 0xFF) bytes[i] = flipped;  // FF 00 stays
  }
  write_bytes(path, bytes);
}

TEST(Faults, DamagedJpegComesBackAsAnUnreadableFrameAndLibjpegStaysQuiet) {
  const fs::path dir = fresh_dir("damaged_jpeg");
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(cv::imwrite((dir / ("f" + std::to_string(i) + ".jpg")).string(), scene({20 + 4 * i, 30})));
  }
  const fs::path damaged = dir / "f1.jpg";
  flip_bytes_mid_scan(damaged);
  // OpenCV alone decodes it: libjpeg prints its warning to stderr, and the frame would reach the tracker.
  testing::internal::CaptureStderr();
  ASSERT_FALSE(cv::imread(damaged.string()).empty());
  ASSERT_NE(testing::internal::GetCapturedStderr().find("Corrupt JPEG data"), std::string::npos);

  testing::internal::CaptureStderr();
  Sequence seq = open_sequence(dir.string());
  const std::optional<Frame> first = seq.frames->next();
  const std::optional<Frame> second = seq.frames->next();
  const std::optional<Frame> third = seq.frames->next();
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");  // the library never prints, libjpeg included
  ASSERT_TRUE(first && second && third);
  EXPECT_FALSE(first->image.empty());
  EXPECT_TRUE(first->error.empty()) << first->error;
  EXPECT_TRUE(second->image.empty());
  const std::string expected = "'" + damaged.string() + "' is a damaged JPEG (libjpeg: Corrupt JPEG data: ";
  EXPECT_EQ(second->error.substr(0, expected.size()), expected) << second->error;
  EXPECT_FALSE(third->image.empty());
  EXPECT_TRUE(third->error.empty()) << third->error;
}

/// The JPEG `image` as cv::imencode writes it with `params`.
std::vector<std::uint8_t> encoded(const cv::Mat& image, const std::vector<int>& params = {}) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(".jpg", image, bytes, params));
  return bytes;
}

/// `jpeg` with an Exif block (APP1) right after its start-of-image marker that gives the orientation `orientation`
/// (TIFF tag 0x0112; 6: the picture is to be turned 90 degrees clockwise).
std::vector<std::uint8_t> with_exif_orientation(const std::vector<std::uint8_t>& jpeg, std::uint8_t orientation) {
  const std::vector<std::uint8_t> exif = {
      'E', 'x', 'i', 'f', 0, 0,                       // Exif header
      'I', 'I', 42, 0, 8, 0, 0, 0,                    // TIFF, little-endian, first IFD at offset 8
      1, 0,                                           // one entry
      0x12, 0x01, 3, 0, 1, 0, 0, 0, orientation, 0, 0, 0,  // Orientation, SHORT, count 1, value
      0, 0, 0, 0};                                    // no next IFD
  const std::size_t length = exif.size() + 2;
  std::vector<std::uint8_t> out(jpeg.begin(), jpeg.begin() + 2);
  out.insert(out.end(), {0xFF, 0xE1, static_cast<std::uint8_t>(length >> 8), static_cast<std::uint8_t>(length)});
  out.insert(out.end(), exif.begin(), exif.end());
  out.insert(out.end(), jpeg.begin() + 2, jpeg.end());
  return out;
}

TEST(Jpeg, IntactFilesDecodePixelForPixelAsOpenCvDecodesThem) {
  cv::Mat colour(77, 101, CV_8UC3);  // odd sizes: partial MCUs at the right and bottom edges
  cv::RNG(4).fill(colour, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(colour, colour, {0, 0}, 1.5);
  cv::Mat grey;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  const std::vector<std::pair<std::string, std::vector<std::uint8_t>>> files = {
      {"colour q95", encoded(colour)},
      {"colour q30", encoded(colour, {cv::IMWRITE_JPEG_QUALITY, 30})},
      {"colour progressive", encoded(colour, {cv::IMWRITE_JPEG_PROGRESSIVE, 1})},
      {"colour 4:4:4", encoded(colour, {cv::IMWRITE_JPEG_LUMA_QUALITY, 90, cv::IMWRITE_JPEG_CHROMA_QUALITY, 80})},
      {"colour restart intervals", encoded(colour, {cv::IMWRITE_JPEG_RST_INTERVAL, 2})},
      {"grey", encoded(grey)},
      {"colour, Exif orientation 6", with_exif_orientation(encoded(colour), 6)},
  };
  for (const auto& [what, bytes] : files) {
    ASSERT_TRUE(is_jpeg(bytes)) << what;
    const JpegDecode d = decode_jpeg(bytes);
    EXPECT_TRUE(d.damage.empty() && d.error.empty()) << what << ": " << d.damage << d.error;
    const cv::Mat expected = cv::imdecode(bytes, cv::IMREAD_COLOR);
    ASSERT_EQ(d.image.type(), CV_8UC3) << what;
    ASSERT_EQ(d.image.size(), expected.size()) << what;
    EXPECT_EQ(cv::norm(d.image, expected, cv::NORM_INF), 0.0) << what;
  }
  // The Exif block is honoured as OpenCV honours it: the picture turned a quarter.
  EXPECT_EQ(decode_jpeg(files.back().second).image.size(), cv::Size(77, 101));
}

TEST(Jpeg, WhatIsNotAJpegIsAnErrorNotACrash) {
  const std::vector<std::uint8_t> intact = encoded(scene({20, 30}));
  const std::vector<std::vector<std::uint8_t>> broken = {
      {0xFF, 0xD8},                                    // a start marker and nothing else
      {0xFF, 0xD8, 0xFF, 0xC0, 0x00},                  // a frame header cut inside its length
      std::vector<std::uint8_t>(intact.begin(), intact.begin() + 40)};  // headers only
  for (const auto& bytes : broken) {
    const JpegDecode d = decode_jpeg(bytes);
    EXPECT_TRUE(d.image.empty());
    EXPECT_FALSE(d.error.empty() && d.damage.empty()) << bytes.size() << " bytes";
  }
}

TEST(Faults, CompleteJpegWithDataAfterItsEndIsRead) {
  const fs::path dir = fresh_dir("jpeg_trailer");
  ASSERT_TRUE(cv::imwrite((dir / "f.jpg").string(), scene({20, 30})));
  std::ofstream(dir / "f.jpg", std::ios::app | std::ios::binary) << "trailing metadata";
  Sequence seq = open_sequence(dir.string());
  const std::optional<Frame> f = seq.frames->next();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->error.empty()) << f->error;
  EXPECT_EQ(f->image.size(), cv::Size(120, 90));
}

TEST(Faults, RunStopsAtAFrameSizeChangeAfterPublishingEveryFrameBeforeIt) {
  Frames frames({scene({20, 30}), scene({22, 30}), scene({24, 30}, {160, 120}), scene({26, 30})});
  auto tracker = create_tracker("tm");
  std::size_t published = 0;
  RunOptions options;
  options.on_frame = [&](const FrameRecord&, const Frame&) { ++published; };
  try {
    run_tracker(*tracker, frames, Box{20, 30, 24, 24}, options);
    ADD_FAILURE() << "a frame size change must stop the run";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "frame 3 (frame 3) is 160x120 but the sequence started with 120x90 frames; boxes cannot carry over a "
              "change of frame size: give a sequence whose frames all have one size");
  }
  EXPECT_EQ(published, 2u);
}

TEST(Faults, EveryTrackerSurvivesGreyAndColourFramesMixed) {
  cv::Mat grey;
  for (const auto& info : available_trackers()) {
    auto t = create_tracker(info.name);
    t->init(scene({40, 30}), {40, 30, 24, 24});
    for (int k = 1; k <= 6; ++k) {
      cv::Mat frame = scene({40 + 2 * k, 30 + k});
      if (k % 2 == 1) cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
      const TrackResult r = t->update(frame);
      if (r.box) {
        EXPECT_TRUE(r.box->valid()) << info.name << " frame " << k;
      }
    }
    // and the other way round: a grey start, colour frames after it
    cv::cvtColor(scene({40, 30}), grey, cv::COLOR_BGR2GRAY);
    auto u = create_tracker(info.name);
    u->init(grey, {40, 30, 24, 24});
    const TrackResult r = u->update(scene({42, 31}));
    if (r.box) {
      EXPECT_TRUE(r.box->valid()) << info.name;
    }
  }
}

TEST(Faults, GreyFramesInAColourStreamTrackAsWellAsColourOnes) {
  // tm, dtm and rtm on the same moving target, once in colour and once with every other frame grey: the same
  // track, except that rtm coasts through the grey frames.
  for (const char* name : {"tm", "dtm", "rtm"}) {
    auto colour = create_tracker(name);
    auto mixed = create_tracker(name);
    colour->init(scene({40, 30}), {40, 30, 24, 24});
    mixed->init(scene({40, 30}), {40, 30, 24, 24});
    for (int k = 1; k <= 6; ++k) {
      const cv::Mat frame = scene({40 + 2 * k, 30 + k});
      cv::Mat grey;
      cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
      const TrackResult a = colour->update(frame);
      const TrackResult b = mixed->update(k % 2 == 1 ? grey : frame);
      ASSERT_TRUE(a.box.has_value() && b.box.has_value()) << name << " frame " << k;
      const Point truth{52.0 + 2 * k, 42.0 + k};
      EXPECT_LT(distance(a.box->centre(), truth), 3.0) << name << " frame " << k;
      EXPECT_LT(distance(b.box->centre(), truth), 3.0) << name << " frame " << k;
      if (std::string(name) == "rtm" && k % 2 == 1) {
        // rtm correlates in colour (rtm.colour): a grey frame, expanded to B = G = R, matches its colour template
        // too weakly to be accepted, so it coasts on its Kalman prediction through that frame.
        EXPECT_EQ(b.status, Status::coasting) << "frame " << k;
      } else {
        EXPECT_LT(distance(a.box->centre(), b.box->centre()), 1.0) << name << " frame " << k;
        EXPECT_EQ(a.status, b.status) << name << " frame " << k;
      }
    }
  }
}

TEST(Faults, EveryTrackerRefusesAFrameOfAnotherSizeAndGoesOn) {
  // Found by fuzz_update (fuzz/corpus/update/medianflow-border-resize.bin, tld-border-resize.bin): OpenCV's
  // Median Flow and TLD threw cv::Exception (an assertion in calcOpticalFlowPyrLK) on a frame of another size.
  for (const auto& info : available_trackers()) {
    auto t = create_tracker(info.name);
    t->init(scene({40, 30}), {40, 30, 24, 24});
    for (const cv::Size size : {cv::Size(60, 40), cv::Size(200, 150), cv::Size(120, 91)}) {
      try {
        t->update(scene({42, 31}, size));
        ADD_FAILURE() << info.name << " accepted a " << size << " frame after a 120x90 init";
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("but the tracker '" + std::string(info.name) +
                                             "' was initialised on a 120x90 frame"),
                  std::string::npos)
            << e.what();
      }
    }
    const TrackResult r = t->update(scene({42, 31}));  // frames of the initial size are tracked as before
    if (r.box) {
      EXPECT_TRUE(r.box->valid()) << info.name;
    }
  }
}

}  // namespace
}  // namespace tmtrack
