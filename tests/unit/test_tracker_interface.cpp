#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string_view>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/sim/scenes.hpp"
#include "tmtrack/track/opencv_trackers.hpp"
#include "tmtrack/track/run.hpp"
#include "tmtrack/track/tm.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// A textured frame with a bright textured square at `at` (top-left), size 24.
cv::Mat scene(cv::Point at, cv::Size size = {160, 120}) {
  cv::Mat frame(size, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 120);
  cv::GaussianBlur(frame, frame, {0, 0}, 3.0);
  cv::Mat target(24, 24, CV_8UC3);
  cv::RNG rng2(11);
  rng2.fill(target, cv::RNG::UNIFORM, 100, 255);
  target.copyTo(frame(cv::Rect(at, cv::Size(24, 24))));
  return frame;
}

TEST(Params, DefaultsOfEveryTrackerValidate) {
  EXPECT_NO_THROW(TmParams{}.validate());
  EXPECT_NO_THROW(KcfParams{}.validate());
  EXPECT_NO_THROW(CsrtParams{}.validate());
  EXPECT_NO_THROW(MilParams{}.validate());
  EXPECT_NO_THROW(MedianFlowParams{}.validate());
  for (const auto& t : available_trackers()) EXPECT_NO_THROW(tracker_params(t.name)) << t.name;
}

TEST(Params, InvalidValueMessageNamesFieldValueAndRule) {
  KcfParams p;
  p.sigma = -1.0;
  EXPECT_EQ(error_of([&] { p.validate(); }), "kcf.sigma must be > 0, got -1");
  EXPECT_EQ(error_of([] { create_tracker("kcf", {{"sigma", "-1"}}); }), "kcf.sigma must be > 0, got -1");
}

TEST(Params, OverridesParseAndUnknownNamesAreListed) {
  const auto entries = tracker_params("tm", {{"method", "sqdiff_normed"}, {"lost_below", "0.25"}});
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].value, "sqdiff_normed");
  EXPECT_EQ(entries[1].value, "0.25");
  EXPECT_NE(error_of([] { tracker_params("tm", {{"metod", "x"}}); }).find("unknown parameter 'tm.metod'"),
            std::string::npos);
  EXPECT_NE(error_of([] { tracker_params("tm", {{"method", "fast"}}); }).find("one of ccoeff_normed"),
            std::string::npos);
  EXPECT_NE(error_of([] { tracker_params("kcf", {{"sigma", "abc"}}); }).find("a finite number"), std::string::npos);
  EXPECT_NE(error_of([] { tracker_params("kcf", {{"sigma", "nan"}}); }).find("a finite number"), std::string::npos);
}

TEST(Factory, UnknownTrackerListsKnownOnes) {
  const std::string e = error_of([] { create_tracker("nope"); });
  EXPECT_NE(e.find("unknown tracker 'nope'"), std::string::npos);
  EXPECT_NE(e.find("csrt"), std::string::npos);
}

TEST(Tracker, InitRejectsBadBoxes) {
  const cv::Mat frame = scene({50, 40});
  auto t = create_tracker("tm");
  EXPECT_NE(error_of([&] { t->init(frame, {10, 10, 0, 5}); }).find("positive width"), std::string::npos);
  EXPECT_NE(error_of([&] { t->init(frame, {10, 10, -4, 5}); }).find("positive width"), std::string::npos);
  EXPECT_NE(error_of([&] { t->init(frame, {NAN, 10, 4, 5}); }).find("finite"), std::string::npos);
  EXPECT_NE(error_of([&] { t->init(frame, {500, 10, 4, 5}); }).find("outside"), std::string::npos);
  EXPECT_NE(error_of([&] { t->init(frame, {0, 0, 400, 50}); }).find("larger than"), std::string::npos);
  EXPECT_NE(error_of([&] { t->init(cv::Mat(), {0, 0, 4, 4}); }).find("empty"), std::string::npos);
  EXPECT_NE(error_of([&] { t->update(frame); }).find("not initialised"), std::string::npos);
}

// A box in fractions of the frame (0.5,0.5,0.2,0.2) is inside the frame: the message says the real rule.
TEST(Tracker, InitSaysASubPixelBoxIsNotInPixels) {
  const cv::Mat frame = scene({50, 40});
  auto t = create_tracker("tm");
  const std::string e = error_of([&] { t->init(frame, {0.5, 0.5, 0.2, 0.2}); });
  EXPECT_NE(e.find("is smaller than one pixel: x,y,w,h are in pixels (0-based, not fractions of the frame) and the "
                   "width and height must be at least 1"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("outside"), std::string::npos) << e;
}

TEST(Tracker, TmFindsATranslatedTargetExactly) {
  auto t = create_tracker("tm");
  t->init(scene({50, 40}), {50, 40, 24, 24});
  const TrackResult r = t->update(scene({71, 55}));
  ASSERT_TRUE(r.box.has_value());
  EXPECT_EQ(*r.box, (Box{71, 55, 24, 24}));
  EXPECT_EQ(r.status, Status::tracking);
  EXPECT_GT(r.score, 0.99);
  EXPECT_GE(r.update_ms, 0.0);
}

TEST(Tracker, EveryOpenCvTrackerFollowsASmallTranslation) {
  for (const char* name : {"kcf", "csrt", "mosse", "mil", "medianflow", "tld"}) {
    auto t = create_tracker(name);
    t->init(scene({60, 45}), {60, 45, 24, 24});
    TrackResult r;
    for (int k = 1; k <= 4; ++k) r = t->update(scene({60 + 2 * k, 45 + k}));
    ASSERT_TRUE(r.box.has_value()) << name;
    // MIL's sampling is random: in a fresh process it follows this translation, but run again in the same process it
    // missed it by 7-13 px in 71 of 100 runs (resetting cv::theRNG() does not change that). Its adapter is KCF's and
    // CSRT's (the current API, integer boxes), checked here on them; for MIL the box must only be valid.
    if (std::string_view(name) == "mil") {
      EXPECT_TRUE(r.box->valid());
      continue;
    }
    EXPECT_LT(distance(r.box->centre(), Point{68 + 12, 49 + 12}), 6.0) << name;
  }
}

TEST(Tracker, EveryTrackerAcceptsGreyFrames) {
  cv::Mat first, second;
  cv::cvtColor(scene({60, 45}), first, cv::COLOR_BGR2GRAY);
  cv::cvtColor(scene({62, 46}), second, cv::COLOR_BGR2GRAY);
  for (const auto& info : available_trackers()) {
    auto t = create_tracker(info.name);
    t->init(first, {60, 45, 24, 24});
    EXPECT_NO_THROW(t->update(second)) << info.name;
  }
}

// Frames reach a tracker three ways: rendered (8-bit grey, `synth:` sources and `tmtrack scenes`), or read from a
// written folder (decoded as BGR, three equal channels). Every tracker must see the same pixels either way, so that
// peers compared on a scene are compared on the same frames: the same boxes, to the last bit.
TEST(Tracker, EveryTrackerGivesTheSameBoxesOnGreyFramesAndOnThemReadBackAsBgr) {
  SceneOptions options;
  options.frames = 12;
  options.size = {320, 240};
  options.seed = 2;
  const auto satellite = make_scene(SceneKind::satellite, options);
  std::vector<cv::Mat> grey, bgr;
  for (int f = 1; f <= options.frames; ++f) {
    grey.push_back(satellite->render(f));
    ASSERT_EQ(grey.back().type(), CV_8UC1);
    std::vector<std::uint8_t> png;
    ASSERT_TRUE(cv::imencode(".png", grey.back(), png));
    bgr.push_back(cv::imdecode(png, cv::IMREAD_COLOR));  // as io/sequence.cpp reads a folder's frame
    ASSERT_EQ(bgr.back().type(), CV_8UC3);
    cv::Mat expanded;
    cv::cvtColor(grey.back(), expanded, cv::COLOR_GRAY2BGR);
    ASSERT_EQ(cv::norm(expanded, bgr.back(), cv::NORM_INF), 0.0) << "frame " << f;
  }
  const Box start = satellite->truth(1).box;
  const auto run = [&](std::string_view name, const std::vector<cv::Mat>& frames) {
    auto tracker = create_tracker(name);
    tracker->init(frames[0], start);
    std::vector<TrackResult> results;
    for (std::size_t f = 1; f < frames.size(); ++f) results.push_back(tracker->update(frames[f]));
    return results;
  };
  for (const auto& info : available_trackers()) {
    // OpenCV's MIL and TLD are not deterministic: two runs on the same grey frames already differ (measured with one
    // thread and the RNG reseeded before each run), so there is nothing exact to compare.
    if (info.name == "mil" || info.name == "tld") continue;
    const std::vector<TrackResult> a = run(info.name, grey);
    const std::vector<TrackResult> b = run(info.name, bgr);
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].box, b[k].box) << info.name << " frame " << k + 2;
      EXPECT_EQ(a[k].status, b[k].status) << info.name << " frame " << k + 2;
      EXPECT_TRUE(a[k].score == b[k].score || (std::isnan(a[k].score) && std::isnan(b[k].score)))
          << info.name << " frame " << k + 2 << ": " << a[k].score << " vs " << b[k].score;
    }
  }
}

TEST(Run, RecordsInitFrameAndEveryUpdate) {
  class Frames final : public FrameSource {
   public:
    std::optional<Frame> next() override {
      if (i_ == 4) return std::nullopt;
      Frame f;
      f.index = i_;
      f.name = std::to_string(i_);
      if (i_ != 2) f.image = scene({50 + 3 * static_cast<int>(i_), 40});
      else f.error = "corrupt";
      ++i_;
      return f;
    }
    std::optional<std::size_t> frame_count() const override { return 4; }

   private:
    std::size_t i_ = 0;
  } frames;
  auto t = create_tracker("tm");
  const RunResult run = run_tracker(*t, frames, {50, 40, 24, 24});
  ASSERT_EQ(run.frames.size(), 4u);
  EXPECT_EQ(*run.frames[0].result.box, (Box{50, 40, 24, 24}));
  EXPECT_EQ(*run.frames[1].result.box, (Box{53, 40, 24, 24}));
  EXPECT_FALSE(run.frames[2].result.box.has_value());
  EXPECT_EQ(run.frames[2].error, "corrupt");
  EXPECT_EQ(*run.frames[3].result.box, (Box{59, 40, 24, 24}));
  EXPECT_EQ(run.failed_frames, 1u);
  EXPECT_EQ(update_timing(run).count, 2u);
}

TEST(Run, TimingStatsNearestRank) {
  std::vector<double> ms;
  for (int i = 1; i <= 200; ++i) ms.push_back(i);
  const TimingStats s = timing_stats(ms);
  EXPECT_DOUBLE_EQ(s.mean, 100.5);
  EXPECT_DOUBLE_EQ(s.median, 100.5);
  EXPECT_DOUBLE_EQ(s.p99, 198.0);
  EXPECT_DOUBLE_EQ(s.max, 200.0);
}

TEST(Factory, TldRefusesBoxesItWouldCrashOrHangOn) {
  // OpenCV 4.6's TLD crashes (SIGSEGV) in init when its scan grid is empty: the grid's loop compares the window's
  // height with the frame's width and its width with the frame's height, after scaling the frame so that the box's
  // short side is 20 pixels. Found by fuzz_update: 70x20 in 120x68 (first), then 52x4 (a box partly above the
  // corner) in 120x36, which the old "at most half the frame" rule let through. And it never returns when no window
  // of the grid overlaps the box by less than 0.2 (13x25 in a 26x30 frame). tmtrack refuses all three with an Error.
  struct Case {
    cv::Size frame;
    Box box;
  };
  for (const Case c : {Case{{120, 68}, Box{2, 2, 70, 20}}, Case{{120, 68}, Box{-10, -19.5, 80, 26}},
                       Case{{120, 36}, Box{-19, -19.99609375, 71, 24}}, Case{{26, 30}, Box{6, 2, 13.4, 25}}}) {
    cv::Mat frame(c.frame, CV_8UC3);
    cv::randu(frame, 0, 255);
    auto tld = create_tracker("tld");
    EXPECT_THROW(tld->init(frame, c.box), Error) << c.box.width << "x" << c.box.height << " in " << c.frame;
  }
  // What the check lets through, OpenCV tracks: boxes over half the frame (the old rule refused 20x40 in 120x68),
  // wide and short ones whose scaled width stays under the scaled frame's height.
  for (const Case c : {Case{{120, 68}, Box{2, 2, 60, 20}}, Case{{120, 68}, Box{2, 2, 20, 40}},
                       Case{{120, 68}, Box{30, 2, 60, 40}}, Case{{240, 136}, Box{10, 10, 140, 25}}}) {
    cv::Mat frame(c.frame, CV_8UC3);
    cv::randu(frame, 0, 255);
    auto tld = create_tracker("tld");
    ASSERT_NO_THROW(tld->init(frame, c.box)) << c.box.width << "x" << c.box.height << " in " << c.frame;
    EXPECT_NO_THROW((void)tld->update(frame));
  }
}

TEST(Factory, TldRefusesBoxesTooSmallAPartOfTheFrameForItsScan) {
  // OpenCV 4.6's TLD scans about 100 windows per scale per unit of frame pixels / box pixels: on OTB_Deer's 704x400
  // frames a 3x3, 2x2, 1x5 or 5x1 box takes it over 20 CPU seconds for init and one update, a 1x1 box more than
  // 4 GB (scripts/tld_small_boxes.py; docs/opencv-trackers.md). tmtrack refuses boxes under 1/20000 of the frame,
  // before OpenCV sees them, and says how large a box must be.
  cv::Mat frame(400, 704, CV_8UC3);
  cv::randu(frame, 0, 255);
  for (const Box box : {Box{10, 10, 1, 1}, Box{10, 10, 2, 2}, Box{10, 10, 3, 3}, Box{10, 10, 1, 5},
                        Box{10, 10, 5, 1}, Box{300, 200, 3.5, 4}}) {
    auto tld = create_tracker("tld");
    try {
      tld->init(frame, box);
      ADD_FAILURE() << "tld accepted a " << box.width << "x" << box.height << " box in a 704x400 frame";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::invalid_value);
      EXPECT_NE(std::string(e.what()).find("tld: the initial box must cover at least 1/20000 of the frame, 15 pixels "
                                           "in the 704x400 frame"),
                std::string::npos)
          << e.what();
    }
  }
  // The bound is the ratio, not the box's size: a 3x3 box in a 176x100 frame (1/1956 of it) is tracked.
  cv::Mat small(100, 176, CV_8UC3);
  cv::randu(small, 0, 255);
  auto tld = create_tracker("tld");
  ASSERT_NO_THROW(tld->init(small, Box{80, 40, 3, 3}));
  EXPECT_NO_THROW((void)tld->update(small));
}

}  // namespace
}  // namespace tmtrack

namespace tmtrack {
namespace {

// A box partly past the frame's corner, 4.195x6 pixels once clipped, on noise (found by fuzz_update: OpenCV's TLD threw
// cv::Exception out of init on it). Every tracker accepts it or refuses it with an Error, and never throws otherwise.
TEST(Tracker, EveryTrackerClipsOrRefusesABoxPartlyOutsideTheFrame) {
  cv::Mat frame(68, 120, CV_8UC3);
  cv::RNG(2).fill(frame, cv::RNG::UNIFORM, 0, 256);
  for (const auto& info : available_trackers()) {
    auto t = create_tracker(info.name);
    bool accepted = true;
    try {
      t->init(frame, Box{-19.8046875, 62, 24, 24});
    } catch (const Error&) {
      accepted = false;
    } catch (const std::exception& e) {
      ADD_FAILURE() << info.name << ": init threw a non-tmtrack exception: " << e.what();
      continue;
    }
    if (!accepted) continue;
    try {
      const TrackResult r = t->update(frame);
      if (r.box) {
        EXPECT_TRUE(r.box->valid()) << info.name;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << info.name << ": update threw: " << e.what();
    }
  }
}

TEST(Factory, MilRefusesBoxesItWouldNeverReturnFrom) {
  // OpenCV 4.6's MIL loops forever in init on a 4×4 or a 1×100 box (found by fuzz_update); tmtrack refuses them.
  cv::Mat frame(200, 200, CV_8UC3);
  cv::randu(frame, 0, 255);
  for (const Box box : {Box{10, 10, 4, 4}, Box{10, 10, 1, 100}, Box{10, 10, 2, 6}}) {
    auto mil = create_tracker("mil");
    EXPECT_THROW(mil->init(frame, box), Error) << box.width << "x" << box.height;
  }
  auto mil = create_tracker("mil");
  EXPECT_NO_THROW(mil->init(frame, Box{10, 10, 5, 4}));
  std::srand(1);  // MIL draws from rand(): leave it as a fresh process has it for the tests that run after this one
}

}  // namespace
}  // namespace tmtrack
