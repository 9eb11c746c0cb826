// The target model: the first frame's appearance and colour, judging boxes (include/tmtrack/track/target_model.hpp).
// scripts/target_model_fit.py computes the same two terms in Python (the same roundings) and fits the coefficients.
#include "tmtrack/track/target_model.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"

namespace tmtrack {

namespace {

constexpr int kBins = TargetModel::kLevels * TargetModel::kLevels * TargetModel::kLevels;
constexpr int kShift = 4;  // 256 / kLevels = 16 = 2^4
static_assert((256 >> kShift) == TargetModel::kLevels);

int round_half_up(double v) { return static_cast<int>(std::floor(v + 0.5)); }

/// An 8-bit patch as CV_32F with zero mean and unit norm (all zero when flat): its dot product with another is ZNCC.
cv::Mat zero_mean_unit_norm(const cv::Mat& pixels) {
  cv::Mat patch;
  pixels.convertTo(patch, CV_32F);
  patch -= cv::mean(patch)[0];
  const double norm = cv::norm(patch);
  if (norm > 1e-6) {
    patch /= norm;
  } else {
    patch.setTo(0.0f);
  }
  return patch;
}

/// The box's pixels (rounded to whole pixels, at least one), with the frame's edge replicated where the box
/// leaves it, resampled to `size` by area averaging; CV_32F, zero mean and unit norm (all zero when flat).
cv::Mat appearance_patch(const cv::Mat& grey, const Box& box, cv::Size size) {
  const int x = round_half_up(box.x), y = round_half_up(box.y);
  const int w = std::max(1, round_half_up(box.width)), h = std::max(1, round_half_up(box.height));
  const cv::Rect wanted(x, y, w, h);
  const cv::Rect inside = wanted & cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat pixels;
  if (inside.empty()) {
    // Wholly outside the frame: the nearest edge pixel's value everywhere (a flat patch, ZNCC 0).
    const int cx = std::clamp(x, 0, grey.cols - 1), cy = std::clamp(y, 0, grey.rows - 1);
    pixels = cv::Mat(h, w, CV_8U, cv::Scalar(grey.at<uchar>(cy, cx)));
  } else if (inside == wanted) {
    pixels = grey(inside);
  } else {
    cv::copyMakeBorder(grey(inside), pixels, inside.y - y, y + h - inside.br().y, inside.x - x, x + w - inside.br().x,
                       cv::BORDER_REPLICATE);
  }
  cv::Mat resized;
  cv::resize(pixels, resized, size, 0.0, 0.0, cv::INTER_AREA);
  return zero_mean_unit_norm(resized);
}

/// As appearance_patch, the box turned back by `angle` degrees about its centre (dtm's convention: the frame point of
/// patch offset d is centre + [cos a, sin a; −sin a, cos a]·S·d, S the box's size over the patch's).
cv::Mat turned_patch(const cv::Mat& grey, const Box& box, cv::Size size, double angle) {
  const double sx = box.width / size.width, sy = box.height / size.height;
  // Reduce the neighbourhood first so that a patch pixel is at least a pixel of the reduced image (no aliasing).
  const double f = std::min(1.0, 1.0 / std::max(1e-6, std::min(sx, sy)));
  const double half = 0.5 * std::hypot(box.width, box.height) + 2.0;
  const Point c = box.centre();
  const cv::Rect wanted(static_cast<int>(std::floor(c.x - half)), static_cast<int>(std::floor(c.y - half)),
                        static_cast<int>(std::ceil(2.0 * half)) + 1, static_cast<int>(std::ceil(2.0 * half)) + 1);
  const cv::Rect inside = wanted & cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat around;
  if (inside.empty()) {
    const int cx = std::clamp(wanted.x, 0, grey.cols - 1), cy = std::clamp(wanted.y, 0, grey.rows - 1);
    around = cv::Mat(wanted.size(), CV_8U, cv::Scalar(grey.at<uchar>(cy, cx)));
  } else {
    cv::copyMakeBorder(grey(inside), around, inside.y - wanted.y, wanted.br().y - inside.br().y,
                       inside.x - wanted.x, wanted.br().x - inside.br().x, cv::BORDER_REPLICATE);
  }
  cv::Mat reduced = around;
  if (f < 1.0) {
    cv::resize(around, reduced,
               cv::Size(std::max(1, static_cast<int>(std::lround(around.cols * f))),
                        std::max(1, static_cast<int>(std::lround(around.rows * f)))),
               0.0, 0.0, cv::INTER_AREA);
  }
  const double fx = static_cast<double>(reduced.cols) / around.cols, fy = static_cast<double>(reduced.rows) / around.rows;
  const double rad = angle * std::acos(-1.0) / 180.0, co = std::cos(rad), si = std::sin(rad);
  // Patch index (i, j) → reduced-image index: centre + A·(i + ½ − w/2, j + ½ − h/2) − ½.
  const double a11 = fx * co * sx, a12 = fx * si * sy, a21 = -fy * si * sx, a22 = fy * co * sy;
  const double ccx = (c.x - wanted.x) * fx, ccy = (c.y - wanted.y) * fy;
  const double ox = 0.5 - size.width / 2.0, oy = 0.5 - size.height / 2.0;
  const cv::Matx23d m(a11, a12, ccx - 0.5 + a11 * ox + a12 * oy, a21, a22, ccy - 0.5 + a21 * ox + a22 * oy);
  cv::Mat sampled;
  cv::warpAffine(reduced, sampled, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return zero_mean_unit_norm(sampled);
}

int quantised(const cv::Vec3b& c) {
  return ((c[0] >> kShift) * TargetModel::kLevels + (c[1] >> kShift)) * TargetModel::kLevels + (c[2] >> kShift);
}

/// Whole-pixel extent [x0, x1) × [y0, y1) of the box (floor of its edges) grown by `margin`, within the frame.
cv::Rect extent(const Box& box, double margin, cv::Size frame) {
  const int x0 = std::max(0, static_cast<int>(std::floor(box.x - margin)));
  const int y0 = std::max(0, static_cast<int>(std::floor(box.y - margin)));
  const int x1 = std::min(frame.width, static_cast<int>(std::floor(box.x + box.width + margin)));
  const int y1 = std::min(frame.height, static_cast<int>(std::floor(box.y + box.height + margin)));
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

/// The margin of the surroundings: half the box's larger side.
double surround_margin(const Box& box) { return 0.5 * std::max(box.width, box.height); }

/// Adds the quantised colours of `rect` to `hist` (kBins counts) and returns the pixel count.
double count_colours(const cv::Mat& bgr, const cv::Rect& rect, std::vector<double>& hist) {
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = rect.x; x < rect.x + rect.width; ++x) hist[quantised(row[x])] += 1.0;
  }
  return static_cast<double>(rect.area());
}

/// Sum of the likelihoods of the colours in `rect`.
double sum_likelihood(const cv::Mat& bgr, const cv::Rect& rect, const std::vector<float>& likelihood) {
  double sum = 0.0;
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = rect.x; x < rect.x + rect.width; ++x) sum += likelihood[quantised(row[x])];
  }
  return sum;
}

/// True when the box and its surroundings have B = G = R everywhere: a grey image stored as BGR, with no colour to
/// learn (the model then judges it as the grey frame it is, and gives the same confidence as on that frame).
bool grey_in_colour(const cv::Mat& bgr, const Box& box) {
  const cv::Rect outer = extent(box, surround_margin(box), bgr.size());
  for (int y = outer.y; y < outer.y + outer.height; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = outer.x; x < outer.x + outer.width; ++x) {
      if (row[x][0] != row[x][1] || row[x][1] != row[x][2]) return false;
    }
  }
  return true;
}

cv::Mat to_grey(const cv::Mat& frame) {
  if (frame.channels() == 1) return frame;
  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace

TargetModelCoefficients target_model_coefficients(bool appearance, bool colour) {
  // Fitted by scripts/target_model_fit.py on the development half of ../shared/datasets (docs/dtm.md).
  if (appearance && colour) return {6.610, 4.896, -2.744};
  if (appearance) return {7.371, 0.0, -2.504};
  if (colour) return {0.0, 9.904, -1.243};
  return {0.0, 0.0, 50.0};  // no evidence used: every box is believed (confidence 1)
}

void TargetModel::init(const cv::Mat& frame, const Box& box) {
  if (!(box.width >= 1.0 && box.height >= 1.0)) throw Error("target model: the initial box is empty");
  const cv::Size size(std::clamp(round_half_up(box.width), kMinPatch, kMaxPatch),
                      std::clamp(round_half_up(box.height), kMinPatch, kMaxPatch));
  first_ = appearance_patch(to_grey(frame), box, size);
  colour_ = params_.colour && frame.channels() == 3 && !grey_in_colour(frame, box);
  likelihood_.clear();
  if (colour_) {
    std::vector<double> object(kBins, 0.0), around(kBins, 0.0);
    const cv::Rect inner = extent(box, 0.0, frame.size());
    const cv::Rect outer = extent(box, surround_margin(box), frame.size());
    const double n_object = count_colours(frame, inner, object);
    std::vector<double> all(kBins, 0.0);
    const double n_all = count_colours(frame, outer, all);
    for (int i = 0; i < kBins; ++i) around[i] = all[i] - object[i];
    const double n_around = n_all - n_object;
    likelihood_.resize(kBins);
    for (int i = 0; i < kBins; ++i) {
      const double po = object[i] / std::max(1.0, n_object);
      const double ps = around[i] / std::max(1.0, n_around);
      likelihood_[i] = static_cast<float>((po + 1e-6) / (po + ps + 2e-6));
    }
  }
}

TargetEvidence TargetModel::judge(const cv::Mat& frame, const Box& box, double angle) const {
  TargetEvidence e;
  if (!initialised()) return e;
  const bool use_colour = colour_ && frame.channels() == 3;
  if (params_.appearance) {
    const cv::Mat patch = angle == 0.0 ? appearance_patch(to_grey(frame), box, first_.size())
                                       : turned_patch(to_grey(frame), box, first_.size(), angle);
    e.appearance = first_.dot(patch);
  }
  if (use_colour) {
    const cv::Rect inner = extent(box, 0.0, frame.size());
    if (!inner.empty()) {
      const cv::Rect outer = extent(box, surround_margin(box), frame.size());
      const double in_sum = sum_likelihood(frame, inner, likelihood_);
      const double all_sum = sum_likelihood(frame, outer, likelihood_);
      const double n_around = static_cast<double>(outer.area() - inner.area());
      const double inside = in_sum / inner.area();
      const double around = n_around > 0 ? (all_sum - in_sum) / n_around : 0.5;
      e.colour = inside - around;
    }
  }
  const TargetModelCoefficients k = target_model_coefficients(params_.appearance, use_colour);
  e.confidence = 1.0 / (1.0 + std::exp(-(k.appearance * e.appearance + k.colour * e.colour + k.bias)));
  return e;
}

std::vector<TargetDetection> TargetModel::detect(const cv::Mat& frame, std::span<const cv::Size2d> sizes,
                                                 int per_size) const {
  std::vector<TargetDetection> found;
  if (!initialised() || !params_.appearance) return found;
  const cv::Mat grey = to_grey(frame);
  const cv::Mat templ = first_;
  for (const cv::Size2d& box_size : sizes) {
    if (!(box_size.width >= 1.0 && box_size.height >= 1.0)) continue;
    const double fx = templ.cols / box_size.width, fy = templ.rows / box_size.height;
    const cv::Size resampled(static_cast<int>(std::lround(grey.cols * fx)),
                             static_cast<int>(std::lround(grey.rows * fy)));
    if (resampled.width < templ.cols || resampled.height < templ.rows) continue;  // the box is larger than the frame
    cv::Mat small, small_f, response;
    cv::resize(grey, small, resampled, 0.0, 0.0, fx < 1.0 && fy < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    small.convertTo(small_f, CV_32F);
    cv::matchTemplate(small_f, templ, response, cv::TM_CCOEFF_NORMED);
    for (int k = 0; k < per_size; ++k) {
      double best = 0.0;
      cv::Point at;
      cv::minMaxLoc(response, nullptr, &best, nullptr, &at);
      if (!(best > -1.0)) break;
      const Box box{at.x / fx, at.y / fy, box_size.width, box_size.height};
      found.push_back({box, judge(frame, box)});
      // The next peak at least half a box away along some axis.
      const cv::Rect suppress = cv::Rect(at.x - templ.cols / 2, at.y - templ.rows / 2, templ.cols + 1, templ.rows + 1) &
                                cv::Rect(0, 0, response.cols, response.rows);
      response(suppress).setTo(-2.0f);
    }
  }
  std::sort(found.begin(), found.end(), [](const TargetDetection& a, const TargetDetection& b) {
    return a.evidence.confidence > b.evidence.confidence;
  });
  return found;
}

}  // namespace tmtrack
