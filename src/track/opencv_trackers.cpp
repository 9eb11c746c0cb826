#include "tmtrack/track/opencv_trackers.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <type_traits>

#include <opencv2/tracking.hpp>
#include <opencv2/tracking/tracking_legacy.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/image.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {

void KcfParams::validate() const {
  require(detect_thresh > 0.0 && detect_thresh <= 1.0, "kcf.detect_thresh", detect_thresh, "in (0, 1]");
  require(sigma > 0.0, "kcf.sigma", sigma, "> 0");
  require(lambda > 0.0, "kcf.lambda", lambda, "> 0");
  require(interp_factor >= 0.0 && interp_factor <= 1.0, "kcf.interp_factor", interp_factor, "in [0, 1]");
  require(output_sigma_factor > 0.0, "kcf.output_sigma_factor", output_sigma_factor, "> 0");
  require(max_patch_size > 0, "kcf.max_patch_size", max_patch_size, "> 0");
}

void CsrtParams::validate() const {
  require(use_hog || use_color_names || use_gray, "csrt.use_hog|use_color_names|use_gray", 0, "at least one true");
  require(template_size > 0, "csrt.template_size", template_size, "> 0");
  require(filter_lr >= 0.0 && filter_lr <= 1.0, "csrt.filter_lr", filter_lr, "in [0, 1]");
  require(number_of_scales >= 1, "csrt.number_of_scales", number_of_scales, ">= 1");
  require(psr_threshold >= 0.0, "csrt.psr_threshold", psr_threshold, ">= 0");
}

void MilParams::validate() const {
  require(sampler_init_in_radius > 0.0, "mil.sampler_init_in_radius", sampler_init_in_radius, "> 0");
  require(sampler_init_max_neg_num >= 1, "mil.sampler_init_max_neg_num", sampler_init_max_neg_num, ">= 1");
  require(sampler_search_win_size > 0.0, "mil.sampler_search_win_size", sampler_search_win_size, "> 0");
  require(sampler_track_in_radius > 0.0, "mil.sampler_track_in_radius", sampler_track_in_radius, "> 0");
  require(sampler_track_max_pos_num >= 1, "mil.sampler_track_max_pos_num", sampler_track_max_pos_num, ">= 1");
  require(sampler_track_max_neg_num >= 1, "mil.sampler_track_max_neg_num", sampler_track_max_neg_num, ">= 1");
  require(feature_set_num_features >= 1, "mil.feature_set_num_features", feature_set_num_features, ">= 1");
}

void MedianFlowParams::validate() const {
  require(points_in_grid >= 2, "medianflow.points_in_grid", points_in_grid, ">= 2");
  require(window_size >= 3, "medianflow.window_size", window_size, ">= 3");
  require(max_level >= 0, "medianflow.max_level", max_level, ">= 0");
  require(max_median_length_of_displacement_difference > 0.0,
          "medianflow.max_median_length_of_displacement_difference", max_median_length_of_displacement_difference,
          "> 0");
}

namespace {

/// Why OpenCV would not survive `init` on `box` (clipped to the frame) in a `frame`-sized image, or empty if it
/// would: a check per tracker, for the OpenCV 4.6 trackers that crash or hang on some boxes instead of refusing them.
using InitCheck = std::function<std::string(cv::Size frame, const cv::Rect2d& box)>;

/// OpenCV 4.6's MIL loops forever in init on boxes under about 20 pixels or 1 pixel wide (measured: 4×4, 2×6 and
/// 1×100 never return; 3×6, 4×5 and 2×20 do), so tmtrack refuses boxes below 3×3 pixels or 20 pixels in area.
std::string mil_init_check(cv::Size /*frame*/, const cv::Rect2d& box) {
  constexpr int kMinSide = 3;
  constexpr int kMinArea = 20;
  const cv::Rect pixels = box;
  if (std::min(pixels.width, pixels.height) >= kMinSide && pixels.area() >= kMinArea) return {};
  return "the initial box must be at least 3x3 pixels and 20 pixels in area inside the frame (OpenCV's MIL never "
         "returns from init on smaller ones), got " + std::to_string(pixels.width) + "x" +
         std::to_string(pixels.height) + "; give a larger box";
}

/// `v` pixels as text: "3" or "2.5".
std::string fmt_size(double v) {
  std::string text = std::to_string(std::round(v * 100.0) / 100.0);
  while (text.back() == '0') text.pop_back();
  if (text.back() == '.') text.pop_back();
  return text;
}

/// OpenCV 4.6's TLD (tldTracker.cpp, tldModel.cpp, tldDetector.cpp) scales the frame by s = 20 / min(w, h) when
/// s > 1, so that the box's smaller side is 20 pixels, and builds a scan grid of windows the shape of the box. The
/// grid's loop tests the window's height against the frame's width and its width against the frame's height (the two
/// are swapped), so a box wider than the scaled frame is tall, or taller than it is wide, gives an empty grid, which
/// init then indexes (SIGSEGV, found by fuzz_update). And init draws negatives from the grid until it has 300 with an
/// overlap under 0.2 with the box: forever when no window has one. This replays that arithmetic; the soak test
/// TldSoak.RefusesExactlyTheBoxesOpenCvCrashesOrHangsOn checks it against OpenCV itself on random frames and boxes,
/// each in a child process (session 17: 600 of 600 crashes, hangs and successes predicted).
///
/// Small boxes do not crash it, but make it scan so many windows (about 100 per scale per unit of the ratio of frame
/// pixels to box pixels, the frame scaled up with the box) that init and update run for minutes or exhaust memory:
/// on OTB_Deer's 704x400 frames, 3x3, 2x2, 1x5 and 5x1 boxes (ratios 31 289 to 70 400) take over 20 CPU seconds for
/// init and one update, and 1x1 (281 600) runs out of 4 GB, while 4x4 (17 600) takes 5 s, 10x10 (2 816) 1.2 s; a
/// 1x1 box in the same frames at 176x100 (17 600 again) takes 12 s. The cost follows the ratio (with the box's
/// shape and content: 3x4 runs past 20 s where 4x3 takes 8), not the box's size, so tmtrack refuses boxes under
/// 1/kMaxFrameToBox of the frame (measured by scripts/tld_small_boxes.py in CPU time: docs/opencv-trackers.md).
std::string tld_init_check(cv::Size frame, const cv::Rect2d& box) {
  constexpr double kMaxFrameToBox = 20000.0;  // frame pixels per box pixel TLD still handles
  const double frame_pixels = static_cast<double>(frame.area());
  if (frame_pixels > kMaxFrameToBox * box.area()) {
    const auto min_pixels = static_cast<long>(std::ceil(frame_pixels / kMaxFrameToBox));
    return "the initial box must cover at least 1/20000 of the frame, " + std::to_string(min_pixels) +
           " pixels in the " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
           " frame (on smaller ones OpenCV's TLD takes from seconds to minutes per frame, or runs out of memory), got " +
           fmt_size(box.width) + "x" + fmt_size(box.height) + "; give a larger box";
  }
  constexpr double kMinSide = 20.0;      // TLD's smallest window side
  constexpr double kScaleStep = 1.2;     // TrackerTLD::Params::scaleStep
  constexpr double kMaxNegOverlap = 0.2; // TrackerTLD::Params::NExpertThreshold
  const double min_dim = std::min(box.width, box.height);
  const double scale = kMinSide / min_dim;
  const double min_w = static_cast<int>(box.width * kMinSide / min_dim);
  const double min_h = static_cast<int>(box.height * kMinSide / min_dim);
  double cols = frame.width, rows = frame.height;
  cv::Rect2d scaled = box;
  if (scale > 1.0) {
    cols = cvRound(frame.width * scale);
    rows = cvRound(frame.height * scale);
    scaled = cv::Rect2d(box.x * scale, box.y * scale, box.width * scale, box.height * scale);
  }
  bool any_window = false;
  for (double h = min_h, w = min_w; h < cols && w < rows;) {
    for (double x = 0; x + w + 1.0 <= cols; x += 0.1 * w) {
      for (double y = 0; y + h + 1.0 <= rows; y += 0.1 * h) {
        any_window = true;
        const cv::Rect2d window(x, y, w, h);
        const double common = (window & scaled).area();
        if (common / (window.area() + scaled.area() - common) < kMaxNegOverlap) return {};
      }
    }
    if (h <= min_h) {  // the grid's scales: down from the box's to 20 pixels, then up from 1.2 times it
      h /= kScaleStep;
      w /= kScaleStep;
      if (h < kMinSide || w < kMinSide) {
        h = min_h * kScaleStep;
        w = min_w * kScaleStep;
      }
    } else {
      h *= kScaleStep;
      w *= kScaleStep;
    }
  }
  const std::string shape = std::to_string(static_cast<int>(box.width)) + "x" +
                            std::to_string(static_cast<int>(box.height)) + " in the " + std::to_string(frame.width) +
                            "x" + std::to_string(frame.height) + " frame";
  if (!any_window) {
    return "OpenCV's TLD crashes on this box's shape, " + shape +
           " (its scan grid is empty when the box scaled to a 20-pixel short side is wider than the scaled frame is "
           "tall, or taller than it is wide); give a box closer to square";
  }
  return "OpenCV's TLD never returns from init on this box, " + shape +
         " (no window of its scan grid lies outside the box); give a smaller box";
}

/// Adapts an OpenCV tracker: `Api` is `cv::Tracker` (current API, integer boxes) or `cv::legacy::Tracker` (sub-pixel
/// boxes, `Rect` is then `cv::Rect2d`). Grey frames are passed as BGR: KCF's colour-names features fail on one channel.
/// The initial box is clipped to the frame; a box the tracker's `InitCheck` says OpenCV would crash or hang on is
/// refused with an Error, and so is a box OpenCV itself refuses. An OpenCV exception during update (a legacy tracker
/// whose own box left the frame) reports the frame as lost instead of escaping.
template <typename Api, typename Rect>
class OpenCvTracker final : public Tracker {
 public:
  OpenCvTracker(std::string_view name, std::vector<ParamEntry> params, std::function<cv::Ptr<Api>()> make,
                InitCheck check = {})
      : name_(name), params_(std::move(params)), make_(std::move(make)), check_(std::move(check)) {}

  std::string_view name() const override { return name_; }
  std::vector<ParamEntry> params() const override { return params_; }

 protected:
  void do_init(const cv::Mat& frame, const Box& box) override {
    const cv::Rect pixels = box.to_rect() & cv::Rect(0, 0, frame.cols, frame.rows);
    Rect rect = pixels;
    if constexpr (std::is_same_v<Rect, cv::Rect2d>) {  // keep the sub-pixel box, clipped to the frame
      rect = box.to_rect2d() & cv::Rect2d(0, 0, frame.cols, frame.rows);
    }
    if (check_) {
      if (const std::string why = check_(frame.size(), cv::Rect2d(rect)); !why.empty()) {
        throw Error(std::string(name_) + ": " + why, ErrorKind::invalid_value);
      }
    }
    tracker_ = make_();
    try {
      tracker_->init(to_bgr(frame), rect);
    } catch (const cv::Exception& e) {
      tracker_.reset();
      throw Error(std::string(name_) + ": OpenCV refused the initial box " + std::to_string(pixels.width) + "x" +
                  std::to_string(pixels.height) + " at " + std::to_string(pixels.x) + "," +
                  std::to_string(pixels.y) + " in the " + std::to_string(frame.cols) + "x" +
                  std::to_string(frame.rows) + " frame: " + e.what());
    }
  }
  TrackResult do_update(const cv::Mat& frame) override {
    TrackResult r;
    Rect rect;
    bool found = false;
    try {
      found = tracker_->update(to_bgr(frame), rect);
    } catch (const cv::Exception&) {
      found = false;  // OpenCV's own state left the frame: the target is lost on this frame
    }
    if (found && rect.area() > 0) {
      r.box = Box{static_cast<double>(rect.x), static_cast<double>(rect.y), static_cast<double>(rect.width),
                  static_cast<double>(rect.height)};
      r.status = Status::tracking;
    }
    return r;
  }

 private:
  std::string_view name_;
  std::vector<ParamEntry> params_;
  std::function<cv::Ptr<Api>()> make_;
  InitCheck check_;
  cv::Ptr<Api> tracker_;
};

using CurrentApiTracker = OpenCvTracker<cv::Tracker, cv::Rect>;
using LegacyOpenCvTracker = OpenCvTracker<cv::legacy::Tracker, cv::Rect2d>;

}  // namespace

std::unique_ptr<Tracker> create_kcf_tracker(const KcfParams& p) {
  p.validate();
  return std::make_unique<CurrentApiTracker>("kcf", param_entries(p), [p] {
    cv::TrackerKCF::Params cv_params;
    cv_params.detect_thresh = static_cast<float>(p.detect_thresh);
    cv_params.sigma = static_cast<float>(p.sigma);
    cv_params.lambda = static_cast<float>(p.lambda);
    cv_params.interp_factor = static_cast<float>(p.interp_factor);
    cv_params.output_sigma_factor = static_cast<float>(p.output_sigma_factor);
    cv_params.resize = p.resize;
    cv_params.max_patch_size = p.max_patch_size;
    cv_params.desc_pca = p.use_color_names ? cv::TrackerKCF::CN : 0;
    cv_params.desc_npca = cv::TrackerKCF::GRAY;
    return cv::TrackerKCF::create(cv_params);
  });
}

std::unique_ptr<Tracker> create_csrt_tracker(const CsrtParams& p) {
  p.validate();
  return std::make_unique<CurrentApiTracker>("csrt", param_entries(p), [p] {
    cv::TrackerCSRT::Params cv_params;
    cv_params.use_hog = p.use_hog;
    cv_params.use_color_names = p.use_color_names;
    cv_params.use_gray = p.use_gray;
    cv_params.use_segmentation = p.use_segmentation;
    cv_params.template_size = static_cast<float>(p.template_size);
    cv_params.filter_lr = static_cast<float>(p.filter_lr);
    cv_params.number_of_scales = p.number_of_scales;
    cv_params.psr_threshold = static_cast<float>(p.psr_threshold);
    return cv::TrackerCSRT::create(cv_params);
  });
}

std::unique_ptr<Tracker> create_mil_tracker(const MilParams& p) {
  p.validate();
  return std::make_unique<CurrentApiTracker>("mil", param_entries(p), [p] {
    cv::TrackerMIL::Params cv_params;
    cv_params.samplerInitInRadius = static_cast<float>(p.sampler_init_in_radius);
    cv_params.samplerInitMaxNegNum = p.sampler_init_max_neg_num;
    cv_params.samplerSearchWinSize = static_cast<float>(p.sampler_search_win_size);
    cv_params.samplerTrackInRadius = static_cast<float>(p.sampler_track_in_radius);
    cv_params.samplerTrackMaxPosNum = p.sampler_track_max_pos_num;
    cv_params.samplerTrackMaxNegNum = p.sampler_track_max_neg_num;
    cv_params.featureSetNumFeatures = p.feature_set_num_features;
    return cv::TrackerMIL::create(cv_params);
  }, mil_init_check);
}

std::unique_ptr<Tracker> create_mosse_tracker(const MosseParams& p) {
  p.validate();
  return std::make_unique<LegacyOpenCvTracker>("mosse", param_entries(p),
                                               [] { return cv::legacy::TrackerMOSSE::create(); });
}

std::unique_ptr<Tracker> create_medianflow_tracker(const MedianFlowParams& p) {
  p.validate();
  return std::make_unique<LegacyOpenCvTracker>("medianflow", param_entries(p), [p] {
    cv::legacy::TrackerMedianFlow::Params cv_params;
    cv_params.pointsInGrid = p.points_in_grid;
    cv_params.winSize = cv::Size(p.window_size, p.window_size);
    cv_params.maxLevel = p.max_level;
    cv_params.maxMedianLengthOfDisplacementDifference = p.max_median_length_of_displacement_difference;
    return cv::legacy::TrackerMedianFlow::create(cv_params);
  });
}

std::unique_ptr<Tracker> create_tld_tracker(const TldParams& p) {
  p.validate();
  return std::make_unique<LegacyOpenCvTracker>(
      "tld", param_entries(p), [] { return cv::legacy::TrackerTLD::create(); }, tld_init_check);
}

}  // namespace tmtrack
