// The library under faults: a JPEG cut short in a folder, a frame size change inside a run, and every tracker of
// the factory fed frames of another size and mixed channel counts (the cases fuzz_update explores at random).
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
