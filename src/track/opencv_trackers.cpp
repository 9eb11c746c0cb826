#include "tmtrack/track/opencv_trackers.hpp"

#include <cmath>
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

/// OpenCV 4.6's MIL loops forever in init on boxes under about 20 pixels or 1 pixel wide (measured: 4×4, 2×6 and
/// 1×100 never return; 3×6, 4×5 and 2×20 do), so tmtrack refuses boxes below 3×3 pixels or 20 pixels in area.
constexpr int kMilMinSide = 3;
constexpr int kMilMinArea = 20;

/// OpenCV 4.6's TLD dereferences a null pointer in init (SIGSEGV, found by fuzz_update) on wide, short boxes that
/// cover more than about 58 % of the frame's width (measured: 70×20 and 70×4 in a 120×68 frame, 140×20 and 230×30
/// in 240×136 crash; 60×4, 60×20, 120×10, 130×10 and 140×25 do not), so tmtrack refuses TLD boxes wider or taller
/// than half the frame.
constexpr double kTldMaxFrameFraction = 0.5;

/// Adapts an OpenCV tracker: `Api` is `cv::Tracker` (current API, integer boxes) or `cv::legacy::Tracker` (sub-pixel
/// boxes, `Rect` is then `cv::Rect2d`). Grey frames are passed as BGR: KCF's colour-names features fail on one channel.
/// The initial box is clipped to the frame; a box smaller than `min_side` x `min_side` or `min_area` pixels inside the
/// frame is refused with an Error (OpenCV's MIL never returns from init on a box under about 20 pixels), and so is a
/// box OpenCV itself refuses. An OpenCV exception during update (a legacy tracker whose own box left the frame)
/// reports the frame as lost instead of escaping.
template <typename Api, typename Rect>
class OpenCvTracker final : public Tracker {
 public:
  OpenCvTracker(std::string_view name, std::vector<ParamEntry> params, std::function<cv::Ptr<Api>()> make,
                int min_side = 1, int min_area = 1, double max_frame_fraction = 1.0)
      : name_(name),
        params_(std::move(params)),
        make_(std::move(make)),
        min_side_(min_side),
        min_area_(min_area),
        max_frame_fraction_(max_frame_fraction) {}

  std::string_view name() const override { return name_; }
  std::vector<ParamEntry> params() const override { return params_; }

 protected:
  void do_init(const cv::Mat& frame, const Box& box) override {
    const cv::Rect pixels = box.to_rect() & cv::Rect(0, 0, frame.cols, frame.rows);
    if (std::min(pixels.width, pixels.height) < min_side_ || pixels.area() < min_area_) {
      throw Error(std::string(name_) + ": the initial box must be at least " + std::to_string(min_side_) + "x" +
                  std::to_string(min_side_) + " pixels and " + std::to_string(min_area_) +
                  " pixels in area inside the frame, got " + std::to_string(pixels.width) + "x" +
                  std::to_string(pixels.height) + "; give a larger box");
    }
    if (pixels.width > max_frame_fraction_ * frame.cols || pixels.height > max_frame_fraction_ * frame.rows) {
      throw Error(std::string(name_) + ": the initial box must cover at most " +
                  std::to_string(static_cast<int>(std::lround(100.0 * max_frame_fraction_))) +
                  " % of the frame along each axis (OpenCV's tracker crashes on larger ones), got " +
                  std::to_string(pixels.width) + "x" + std::to_string(pixels.height) + " in the " +
                  std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " frame; give a smaller box");
    }
    Rect rect = pixels;
    if constexpr (std::is_same_v<Rect, cv::Rect2d>) {  // keep the sub-pixel box, clipped to the frame
      rect = box.to_rect2d() & cv::Rect2d(0, 0, frame.cols, frame.rows);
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
  int min_side_;
  int min_area_;
  double max_frame_fraction_;  // of the frame's width and height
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
  }, kMilMinSide, kMilMinArea);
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
      "tld", param_entries(p), [] { return cv::legacy::TrackerTLD::create(); }, 1, 1, kTldMaxFrameFraction);
}

}  // namespace tmtrack
