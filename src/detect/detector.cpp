#include "tmtrack/detect/detector.hpp"

#include <map>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/image.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {

template <>
std::span<const std::string_view> enum_names<CameraMotion>() {
  static constexpr std::array<std::string_view, 4> names = {"none", "phase_correlation", "ecc_translation",
                                                            "ecc_euclidean"};
  return names;
}

void DetectorParams::validate() const {
  const int motion = static_cast<int>(camera_motion);
  require(motion >= 0 && motion < static_cast<int>(enum_names<CameraMotion>().size()), "detector.camera_motion", motion,
          "a CameraMotion value");
  require(std::isfinite(motion_scale) && motion_scale > 0.0 && motion_scale <= 1.0, "detector.motion_scale",
          motion_scale, "in (0, 1]");
  require(ecc_iterations >= 1, "detector.ecc_iterations", ecc_iterations, ">= 1");
  require(std::isfinite(ecc_epsilon) && ecc_epsilon > 0.0, "detector.ecc_epsilon", ecc_epsilon, "> 0");
  require(std::isfinite(blur_sigma) && blur_sigma >= 0.0, "detector.blur_sigma", blur_sigma, ">= 0");
  require(difference_threshold >= 1 && difference_threshold <= 254, "detector.difference_threshold",
          difference_threshold, "in [1, 254]");
  require(border_margin >= 0, "detector.border_margin", border_margin, ">= 0");
  require(opening_radius >= 0, "detector.opening_radius", opening_radius, ">= 0");
  require(closing_radius >= 0, "detector.closing_radius", closing_radius, ">= 0");
  require(min_area >= 1, "detector.min_area", min_area, ">= 1");
  require(min_side >= 1, "detector.min_side", min_side, ">= 1");
  require(merge_gap >= 0, "detector.merge_gap", merge_gap, ">= 0");
  require(persistence_frames >= 1, "detector.persistence_frames", persistence_frames, ">= 1");
  require(std::isfinite(association_factor) && association_factor > 0.0, "detector.association_factor",
          association_factor, "> 0");
  require(difference_frames >= 1 && difference_frames <= 10, "detector.difference_frames", difference_frames,
          "in [1, 10]");
  require(std::isfinite(min_motion_consistency) && min_motion_consistency >= 0.0 && min_motion_consistency <= 1.0,
          "detector.min_motion_consistency", min_motion_consistency, "in [0, 1]");
  require(std::isfinite(min_net_motion_px) && min_net_motion_px >= 0.0, "detector.min_net_motion_px",
          min_net_motion_px, ">= 0");
}

namespace {

const cv::Matx23d kIdentity(1, 0, 0, 0, 1, 0);

void check_pair(const cv::Mat& previous, const cv::Mat& current, const char* what) {
  for (const cv::Mat* m : {&previous, &current}) {
    if (m->empty() || m->depth() != CV_8U || (m->channels() != 1 && m->channels() != 3)) {
      throw Error(std::string(what) + ": expected non-empty 8-bit grey or BGR frames");
    }
  }
  if (previous.size() != current.size()) {
    throw Error(std::string(what) + ": the frames differ in size (" + std::to_string(previous.cols) + "x" +
                std::to_string(previous.rows) + " and " + std::to_string(current.cols) + "x" +
                std::to_string(current.rows) + ")");
  }
}

cv::Mat as_float(const cv::Mat& grey, double scale) {
  cv::Mat small;
  if (scale < 1.0) {
    cv::resize(grey, small, {}, scale, scale, cv::INTER_AREA);
  } else {
    small = grey;
  }
  cv::Mat f;
  small.convertTo(f, CV_32F);
  return f;
}

/// b ∘ a: first `a`, then `b`.
cv::Matx23d compose(const cv::Matx23d& b, const cv::Matx23d& a) {
  cv::Matx23d out;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = b(r, 0) * a(0, c) + b(r, 1) * a(1, c) + (c == 2 ? b(r, 2) : 0.0);
  }
  return out;
}

Point apply(const cv::Matx23d& w, const Point& p) {
  return {w(0, 0) * p.x + w(0, 1) * p.y + w(0, 2), w(1, 0) * p.x + w(1, 1) * p.y + w(1, 2)};
}

/// A connected moving region: its box (image coordinates) and number of moving pixels.
struct Blob {
  Box box;
  double area = 0.0;
};

bool near(const Box& a, const Box& b, double gap) {
  return a.x <= b.x + b.width + gap && b.x <= a.x + a.width + gap && a.y <= b.y + b.height + gap &&
         b.y <= a.y + a.height + gap;
}

Box unite(const Box& a, const Box& b) {
  const double x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const double x1 = std::max(a.x + a.width, b.x + b.width), y1 = std::max(a.y + a.height, b.y + b.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

/// Step 3: connected components of `mask` (whose top-left is `origin` in the image), merged when close, filtered.
std::vector<Blob> blobs_of(const cv::Mat& mask, cv::Point origin, const DetectorParams& p) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> blobs;
  for (int i = 1; i < n; ++i) {
    blobs.push_back({{static_cast<double>(stats.at<int>(i, cv::CC_STAT_LEFT) + origin.x),
                      static_cast<double>(stats.at<int>(i, cv::CC_STAT_TOP) + origin.y),
                      static_cast<double>(stats.at<int>(i, cv::CC_STAT_WIDTH)),
                      static_cast<double>(stats.at<int>(i, cv::CC_STAT_HEIGHT))},
                     static_cast<double>(stats.at<int>(i, cv::CC_STAT_AREA))});
  }
  // Merge boxes closer than merge_gap until no pair is left (the leading and trailing edges of one object).
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < blobs.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < blobs.size() && !merged; ++j) {
        if (near(blobs[i].box, blobs[j].box, p.merge_gap)) {
          blobs[i].box = unite(blobs[i].box, blobs[j].box);
          blobs[i].area += blobs[j].area;
          blobs.erase(blobs.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
  }
  std::erase_if(blobs, [&](const Blob& b) {
    return b.area < p.min_area || b.box.width < p.min_side || b.box.height < p.min_side;
  });
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.area > b.area; });
  return blobs;
}

/// Step 4: the union of the previous and the current position, trimmed on the trailing side by `d`.
Box trim(const Box& b, const Point& d) {
  Box t = b;
  if (std::abs(d.x) < b.width) {
    if (d.x > 0.0) t.x += d.x;
    t.width -= std::abs(d.x);
  }
  if (std::abs(d.y) < b.height) {
    if (d.y > 0.0) t.y += d.y;
    t.height -= std::abs(d.y);
  }
  return t;
}

Detection make_detection(const cv::Mat& frame, const Box& box, double area, int frame_index) {
  Detection d;
  d.box = clip(box, frame.size());
  d.area = area;
  d.frame_index = frame_index;
  const cv::Rect r = d.box.to_rect() & cv::Rect(0, 0, frame.cols, frame.rows);
  if (!r.empty()) d.templ = frame(r).clone();
  return d;
}

cv::Mat structuring(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1});
}

}  // namespace

cv::Matx23d estimate_camera_motion(const cv::Mat& previous, const cv::Mat& current, const DetectorParams& params) {
  check_pair(previous, current, "estimate_camera_motion");
  params.validate();
  if (params.camera_motion == CameraMotion::none) return kIdentity;
  const double s = params.motion_scale;
  const cv::Mat prev_f = as_float(to_grey(previous), s);
  const cv::Mat curr_f = as_float(to_grey(current), s);
  cv::Mat hanning;
  cv::createHanningWindow(hanning, prev_f.size(), CV_32F);
  // phaseCorrelate(a, b) returns the shift t with b(p + t) ≈ a(p): previous → current. It multiplies its inputs by
  // the window in place when their size needs no DFT padding (OpenCV 4.6), so it gets copies.
  const cv::Point2d t = cv::phaseCorrelate(prev_f.clone(), curr_f.clone(), hanning);
  cv::Matx23d warp(1, 0, t.x / s, 0, 1, t.y / s);
  if (params.camera_motion == CameraMotion::phase_correlation) return warp;

  // ECC maps template (current) coordinates into input (previous) coordinates; start from the inverse shift.
  cv::Mat ecc = (cv::Mat_<float>(2, 3) << 1, 0, static_cast<float>(-t.x), 0, 1, static_cast<float>(-t.y));
  const int model = params.camera_motion == CameraMotion::ecc_euclidean ? cv::MOTION_EUCLIDEAN : cv::MOTION_TRANSLATION;
  try {
    cv::findTransformECC(
        curr_f, prev_f, ecc, model,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, params.ecc_iterations, params.ecc_epsilon),
        cv::noArray(), 5);
  } catch (const cv::Exception&) {
    return warp;  // not converged: keep the phase-correlation estimate (documented)
  }
  cv::Mat forward;
  cv::invertAffineTransform(ecc, forward);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) warp(r, c) = forward.at<float>(r, c);
    warp(r, 2) = forward.at<float>(r, 2) / s;
  }
  return warp;
}

cv::Mat motion_mask(const cv::Mat& previous, const cv::Mat& current, const cv::Matx23d& warp, const cv::Rect& region,
                    const DetectorParams& params) {
  check_pair(previous, current, "motion_mask");
  params.validate();
  const cv::Rect r = region & cv::Rect(0, 0, current.cols, current.rows);
  if (r.empty()) return cv::Mat(0, 0, CV_8U);
  const cv::Mat prev_grey = to_grey(previous);
  const cv::Mat curr_grey = to_grey(current);

  // Warp the previous frame straight into the region's coordinates: shift the map by −region.tl().
  cv::Matx23d w = warp;
  w(0, 2) -= r.x;
  w(1, 2) -= r.y;
  cv::Mat aligned, valid;
  cv::warpAffine(prev_grey, aligned, w, r.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::warpAffine(cv::Mat(prev_grey.size(), CV_8U, cv::Scalar(255)), valid, w, r.size(), cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  // Both frames must cover a pixel: the current frame's own border counts too.
  cv::Mat inside(r.size(), CV_8U, cv::Scalar(0));
  const int m = params.border_margin;
  const cv::Rect interior = cv::Rect(m, m, current.cols - 2 * m, current.rows - 2 * m) - r.tl();
  inside(interior & cv::Rect(0, 0, r.width, r.height)).setTo(255);
  if (m > 0) cv::erode(valid, valid, structuring(m), {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  valid &= inside;

  cv::Mat curr = curr_grey(r);
  if (params.blur_sigma > 0.0) {
    cv::GaussianBlur(aligned, aligned, {0, 0}, params.blur_sigma);
    cv::Mat blurred;
    cv::GaussianBlur(curr, blurred, {0, 0}, params.blur_sigma);
    curr = blurred;
  }
  cv::Mat diff, mask;
  cv::absdiff(curr, aligned, diff);
  cv::threshold(diff, mask, params.difference_threshold, 255, cv::THRESH_BINARY);
  mask &= valid;
  if (params.opening_radius > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, structuring(params.opening_radius));
  if (params.closing_radius > 0) cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, structuring(params.closing_radius));
  return mask;
}

std::vector<Detection> detect_in_region(const cv::Mat& previous, const cv::Mat& current, const cv::Rect& region,
                                        const DetectorParams& params, const Point& displacement, int frame_index) {
  const cv::Matx23d warp = estimate_camera_motion(previous, current, params);
  const cv::Rect r = region & cv::Rect(0, 0, current.cols, current.rows);
  std::vector<Detection> out;
  if (r.empty()) return out;
  const cv::Mat mask = motion_mask(previous, current, warp, r, params);
  const Point v = is_finite(displacement) ? displacement : Point{0.0, 0.0};
  for (const Blob& b : blobs_of(mask, r.tl(), params)) {
    // The union box is camera-compensated: the previous position it covers is warp(previous), so the trim is the
    // object's displacement relative to the camera motion, c − warp(c − v) (v − t for a translation t).
    const Point c = b.box.centre();
    const Point before = apply(warp, {c.x - v.x, c.y - v.y});
    out.push_back(make_detection(current, trim(b.box, {c.x - before.x, c.y - before.y}), b.area, frame_index));
  }
  return out;
}

MovingObjectDetector::MovingObjectDetector(const DetectorParams& params) : params_(params) { params_.validate(); }

void MovingObjectDetector::reset() {
  previous_.release();
  history_.clear();
  history_warps_.clear();
  last_mask_.release();
  last_warp_ = kIdentity;
  candidates_.clear();
  frames_ = 0;
  next_id_ = 0;
}

std::vector<Detection> MovingObjectDetector::process(const cv::Mat& frame) {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3)) {
    throw Error("MovingObjectDetector::process: expected a non-empty 8-bit grey or BGR frame");
  }
  const int index = frames_++;
  std::vector<Detection> out;
  if (previous_.empty()) {
    previous_ = frame.clone();
    history_.push_back(previous_);
    return out;
  }
  check_pair(previous_, frame, "MovingObjectDetector::process");
  last_warp_ = estimate_camera_motion(previous_, frame, params_);
  history_warps_.push_back(last_warp_);
  // Difference against the oldest kept frame (difference_frames back, fewer at the start), the warps chained.
  cv::Matx23d warp = kIdentity;
  for (const cv::Matx23d& w : history_warps_) warp = compose(w, warp);
  const int span = static_cast<int>(history_warps_.size());
  last_mask_ = motion_mask(history_.front(), frame, warp, cv::Rect(0, 0, frame.cols, frame.rows), params_);
  const std::vector<Blob> blobs = blobs_of(last_mask_, {0, 0}, params_);

  // Persistence: each blob continues the nearest candidate of the previous frame (moved by the camera and by its
  // own displacement), or starts a new one. Candidates not seen in this frame are dropped.
  std::vector<Candidate> next;
  std::vector<bool> taken(candidates_.size(), false);
  for (const Blob& b : blobs) {
    const Point c = b.box.centre();
    int best = -1;
    double best_distance = 0.0;
    for (std::size_t i = 0; i < candidates_.size(); ++i) {
      if (taken[i]) continue;
      const Candidate& k = candidates_[i];
      const Point expected = apply(last_warp_, k.union_box.centre());
      const Point predicted{expected.x + k.displacement.x, expected.y + k.displacement.y};
      const double dist = distance(c, predicted);
      const double limit = params_.association_factor * std::max(k.union_box.width, k.union_box.height);
      if (dist <= limit && (best < 0 || dist < best_distance)) {
        best = static_cast<int>(i);
        best_distance = dist;
      }
    }
    Candidate k;
    k.union_box = b.box;
    if (best >= 0) {
      taken[best] = true;
      const Candidate& prev = candidates_[best];
      const Point expected = apply(last_warp_, prev.union_box.centre());
      k.id = prev.id;
      k.frames_seen = prev.frames_seen + 1;
      k.displacement = {c.x - expected.x, c.y - expected.y};
      k.net = {prev.net.x + k.displacement.x, prev.net.y + k.displacement.y};
      k.path = prev.path + std::hypot(k.displacement.x, k.displacement.y);
    } else {
      k.id = next_id_++;
    }
    const double travelled = std::hypot(k.net.x, k.net.y);
    const bool consistent = params_.min_motion_consistency <= 0.0 ||
                            (k.path > 0.0 && travelled >= params_.min_motion_consistency * k.path);
    const bool travels = travelled >= params_.min_net_motion_px;
    if (k.frames_seen >= params_.persistence_frames && consistent && travels) {
      // The union spans `span` frames of motion: trim by that many displacements. Over several frames, by the mean
      // displacement since the candidate was first seen (a slow object's moves by whole pixels only now and then).
      const int moves = k.frames_seen - 1;
      const Point per_frame = span > 1 && moves > 0 ? Point{k.net.x / moves, k.net.y / moves} : k.displacement;
      const Box trimmed = trim(b.box, {per_frame.x * span, per_frame.y * span});
      Detection d = make_detection(frame, trimmed, b.area, index);
      d.id = k.id;
      d.frames_seen = k.frames_seen;
      out.push_back(std::move(d));
    }
    next.push_back(k);
  }
  candidates_ = std::move(next);
  previous_ = frame.clone();
  history_.push_back(previous_);
  while (static_cast<int>(history_.size()) > params_.difference_frames) {
    history_.pop_front();
    history_warps_.pop_front();
  }
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) { return a.id < b.id; });
  return out;
}

Initialiser detector_initialiser(const DetectorParams& params) {
  struct State {
    MovingObjectDetector detector;
    std::map<int, Box> last;  ///< each candidate's box in the previous frame
  };
  auto state = std::make_shared<State>(State{MovingObjectDetector(params), {}});
  return [state](const Frame& frame) -> std::optional<Box> {
    if (frame.image.empty()) return std::nullopt;
    std::vector<Detection> found;
    try {
      found = state->detector.process(frame.image);
    } catch (const Error&) {  // the stream changed size: start detecting afresh from this frame
      state->detector.reset();
      state->last.clear();
      found = state->detector.process(frame.image);
    }
    // Start on the largest object whose box has settled: within 20 % of its previous frame's box in width and
    // height (a box that is still growing is only part of the object, e.g. its first moving edge).
    const Detection* best = nullptr;
    std::map<int, Box> now;
    for (const auto& d : found) {
      now[d.id] = d.box;
      const auto it = state->last.find(d.id);
      if (it == state->last.end()) continue;
      const Box& before = it->second;
      const bool settled = std::abs(d.box.width - before.width) <= 0.2 * d.box.width &&
                           std::abs(d.box.height - before.height) <= 0.2 * d.box.height;
      if (settled && (!best || d.box.area() > best->box.area())) best = &d;
    }
    state->last = std::move(now);
    if (!best) return std::nullopt;
    return best->box;
  };
}

}  // namespace tmtrack
