#include "tmtrack/track/tm.hpp"

#include <array>

#include <opencv2/imgproc.hpp>

#include "core/image.hpp"

namespace tmtrack {

template <>
std::span<const std::string_view> enum_names<TmMethod>() {
  static constexpr std::array<std::string_view, 3> names = {"ccoeff_normed", "ccorr_normed", "sqdiff_normed"};
  return names;
}

void TmParams::validate() const {
  require(lost_below >= -1.0 && lost_below <= 1.0, "tm.lost_below", lost_below, "in [-1, 1]");
}

namespace {

class TmTracker final : public Tracker {
 public:
  explicit TmTracker(const TmParams& params) : params_(params) {}

  std::string_view name() const override { return "tm"; }
  std::vector<ParamEntry> params() const override { return param_entries(params_); }

 protected:
  void do_init(const cv::Mat& frame, const Box& box) override {
    const cv::Rect rect = box.to_rect() & cv::Rect(0, 0, frame.cols, frame.rows);
    to_grey(frame)(rect).copyTo(template_);
    size_ = {static_cast<double>(rect.width), static_cast<double>(rect.height)};
  }

  TrackResult do_update(const cv::Mat& frame) override {
    TrackResult r;
    const cv::Mat grey = to_grey(frame);
    cv::matchTemplate(grey, template_, response_, opencv_method());
    double min_value = 0.0, max_value = 0.0;
    cv::Point min_loc, max_loc;
    cv::minMaxLoc(response_, &min_value, &max_value, &min_loc, &max_loc);
    const bool minimise = params_.method == TmMethod::sqdiff_normed;
    const cv::Point best = minimise ? min_loc : max_loc;
    r.cost = minimise ? min_value : max_value;
    r.score = minimise ? 1.0 - min_value : max_value;
    const Box box{static_cast<double>(best.x), static_cast<double>(best.y), size_.x, size_.y};
    r.measured = box.centre();
    if (r.score < params_.lost_below) return r;
    r.box = box;
    r.status = Status::tracking;
    return r;
  }

 private:
  int opencv_method() const {
    switch (params_.method) {
      case TmMethod::ccoeff_normed: return cv::TM_CCOEFF_NORMED;
      case TmMethod::ccorr_normed: return cv::TM_CCORR_NORMED;
      case TmMethod::sqdiff_normed: return cv::TM_SQDIFF_NORMED;
    }
    return cv::TM_CCOEFF_NORMED;
  }

  TmParams params_;
  cv::Mat template_;
  cv::Mat response_;
  Point size_;
};

}  // namespace

std::unique_ptr<Tracker> create_tm_tracker(const TmParams& params) {
  params.validate();
  return std::make_unique<TmTracker>(params);
}

}  // namespace tmtrack
