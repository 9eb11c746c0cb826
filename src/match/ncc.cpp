#include "tmtrack/match/ncc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {
namespace {

std::string describe(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " depth " + std::to_string(m.depth()) + " with " +
         std::to_string(m.channels()) + " channels";
}

void check_pair(const cv::Mat& image, const cv::Mat& templ, int channels, const char* what) {
  if (image.empty() || templ.empty()) throw Error(std::string(what) + ": the image and the template must not be empty");
  if (image.channels() != channels || templ.channels() != channels) {
    throw Error(std::string(what) + ": expected " + std::to_string(channels) + "-channel image and template, got " +
                describe(image) + " and " + describe(templ));
  }
  if (image.depth() != templ.depth() || (image.depth() != CV_8U && image.depth() != CV_32F)) {
    throw Error(std::string(what) + ": image and template must both be 8-bit or both 32-bit float, got " +
                describe(image) + " and " + describe(templ));
  }
  if (image.cols < templ.cols || image.rows < templ.rows) {
    throw Error(std::string(what) + ": the template (" + describe(templ) + ") is larger than the image (" +
                describe(image) + ")");
  }
}

cv::Mat ncc_unchecked(const cv::Mat& image, const cv::Mat& templ) {
  cv::Mat response;
  cv::matchTemplate(image, templ, response, cv::TM_CCOEFF_NORMED);
  return response;
}

/// A flat channel: standard deviation below kFlatChannelStd (float images are taken to be on the 0–255 scale).
bool channel_is_flat(const cv::Mat& channel) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(channel, mean, stddev);
  return stddev[0] < kFlatChannelStd;
}

cv::Mat colour_unchecked(const cv::Mat& image, const cv::Mat& templ, int* channels_used) {
  std::array<cv::Mat, 3> image_channels, templ_channels;
  cv::split(image, image_channels.data());
  cv::split(templ, templ_channels.data());
  cv::Mat product(image.rows - templ.rows + 1, image.cols - templ.cols + 1, CV_32F, cv::Scalar(1.0));
  int used = 0;
  for (int c = 0; c < 3; ++c) {
    if (channel_is_flat(templ_channels[c])) continue;
    cv::Mat response = ncc_unchecked(image_channels[c], templ_channels[c]);
    cv::max(response, 0.0, response);
    product = product.mul(response);
    ++used;
  }
  if (used == 0) product.setTo(0.0);
  if (channels_used) *channels_used = used;
  return product;
}

cv::Mat correlate_unchecked(const cv::Mat& image, const cv::Mat& templ, Correlation mode, int* channels_used) {
  if (mode == Correlation::colour) return colour_unchecked(image, templ, channels_used);
  if (channels_used) *channels_used = 1;
  return ncc_unchecked(image, templ);
}

int channels_of(Correlation mode) { return mode == Correlation::colour ? 3 : 1; }

cv::Mat resize_template(const cv::Mat& templ, cv::Size size) {
  if (size == templ.size()) return templ;
  cv::Mat out;
  const bool shrinking = size.area() < templ.size().area();
  cv::resize(templ, out, size, 0.0, 0.0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

}  // namespace

cv::Mat ncc_map(const cv::Mat& image, const cv::Mat& templ) {
  check_pair(image, templ, 1, "ncc_map");
  return ncc_unchecked(image, templ);
}

cv::Mat colour_ncc_map(const cv::Mat& image, const cv::Mat& templ, int* channels_used) {
  check_pair(image, templ, 3, "colour_ncc_map");
  return colour_unchecked(image, templ, channels_used);
}

cv::Mat correlation_map(const cv::Mat& image, const cv::Mat& templ, Correlation mode, int* channels_used) {
  check_pair(image, templ, channels_of(mode), "correlation_map");
  return correlate_unchecked(image, templ, mode, channels_used);
}

double peak_score(double peak, int channels) {
  if (channels <= 0 || !std::isfinite(peak) || peak <= 0.0) return 0.0;
  const double s = channels == 1 ? peak : std::pow(peak, 1.0 / channels);
  return std::min(s, 1.0);
}

Peak best_peak(const cv::Mat& response) {
  Peak p;
  if (response.empty()) return p;
  double max_value = 0.0;
  cv::minMaxLoc(response, nullptr, &max_value, nullptr, &p.location);
  p.value = max_value;
  return p;
}

WindowMatch match_in_window(const cv::Mat& image, const cv::Rect& window, const cv::Mat& templ, Correlation mode) {
  if (image.empty() || templ.empty()) throw Error("match_in_window: the image and the template must not be empty");
  WindowMatch m;
  m.window = window & cv::Rect(0, 0, image.cols, image.rows);
  m.channels = mode == Correlation::colour ? 0 : 1;
  if (m.window.width < templ.cols || m.window.height < templ.rows) return m;
  m.response = correlation_map(image(m.window), templ, mode, &m.channels);
  const Peak p = best_peak(m.response);
  m.peak = p.value;
  m.score = peak_score(m.peak, m.channels);
  m.box = {static_cast<double>(m.window.x + p.location.x), static_cast<double>(m.window.y + p.location.y),
           static_cast<double>(templ.cols), static_cast<double>(templ.rows)};
  return m;
}

WindowMatch match_resized(const cv::Mat& image, const cv::Rect& window, const cv::Mat& templ, double template_bottom,
                          const GroundCamera& camera, Correlation mode, const ResizeOptions& options) {
  if (image.empty() || templ.empty()) throw Error("match_resized: the image and the template must not be empty");
  camera.validate();
  require(options.every_rows >= 1, "resize.every_rows", options.every_rows, ">= 1");
  require(options.min_template_side >= 1, "resize.min_template_side", options.min_template_side, ">= 1");
  const double horizon = camera.horizon_row();
  if (!std::isfinite(template_bottom) || template_bottom <= horizon) {
    throw Error("match_resized: the template's bottom edge (row " + std::to_string(template_bottom) +
                ") must lie below the horizon (row " + std::to_string(horizon) + ")");
  }
  if (image.channels() != channels_of(mode) || templ.channels() != channels_of(mode) ||
      image.depth() != templ.depth() || (image.depth() != CV_8U && image.depth() != CV_32F)) {
    throw Error("match_resized: expected " + std::to_string(channels_of(mode)) +
                "-channel image and template of the same depth (8-bit or 32-bit float), got " + describe(image) +
                " and " + describe(templ));
  }

  WindowMatch m;
  m.window = window & cv::Rect(0, 0, image.cols, image.rows);
  m.channels = mode == Correlation::colour ? 0 : 1;
  if (m.window.empty()) return m;
  const cv::Rect& w = m.window;
  m.response.create(w.height, w.width, CV_32F);
  m.response.setTo(-1.0);

  const int n = options.every_rows;
  const int window_bottom = w.y + w.height;  // largest candidate bottom edge (exclusive row index)
  // Bands of candidate bottom edges e ∈ [band_low, band_high], from the bottom of the window upwards.
  for (int band_high = window_bottom; band_high > w.y; band_high -= n) {
    const int band_low_full = std::max(band_high - n + 1, w.y + 1);
    const double band_centre = 0.5 * (band_low_full + band_high);
    if (band_centre <= horizon) break;  // at or above the horizon: nothing on the ground is seen there
    const double s = camera.scale_between_rows(template_bottom, band_centre);
    const cv::Size size(static_cast<int>(std::lround(templ.cols * s)), static_cast<int>(std::lround(templ.rows * s)));
    if (size.width < options.min_template_side || size.height < options.min_template_side) continue;
    if (size.width > w.width) continue;
    const int band_low = std::max(band_low_full, w.y + size.height);  // the template's top must stay in the window
    if (band_low > band_high) continue;
    const cv::Rect strip(w.x, band_low - size.height, w.width, band_high - band_low + size.height);
    int used = 0;
    const cv::Mat band_response = correlate_unchecked(image(strip), resize_template(templ, size), mode, &used);
    // band_response row k ↔ bottom edge band_low + k; response row r ↔ bottom edge w.y + 1 + r.
    band_response.copyTo(m.response(cv::Rect(0, band_low - w.y - 1, band_response.cols, band_response.rows)));
    const Peak p = best_peak(band_response);
    if (p.value > m.peak) {
      m.peak = p.value;
      m.channels = used;
      const int bottom = band_low + p.location.y;
      m.box = {static_cast<double>(w.x + p.location.x), static_cast<double>(bottom - size.height),
               static_cast<double>(size.width), static_cast<double>(size.height)};
    }
  }
  m.score = peak_score(m.peak, m.channels);
  return m;
}

int count_false_peaks(const cv::Mat& response, double threshold, const cv::Point& true_peak, int exclusion_radius,
                      int suppression_radius) {
  if (response.empty()) return 0;
  if (response.type() != CV_32F || response.channels() != 1) {
    throw Error("count_false_peaks: the response must be CV_32F with one channel, got " + describe(response));
  }
  require(suppression_radius >= 1, "count_false_peaks.suppression_radius", suppression_radius, ">= 1");
  require(exclusion_radius >= 0, "count_false_peaks.exclusion_radius", exclusion_radius, ">= 0");
  cv::Mat dilated;
  const int side = 2 * suppression_radius + 1;
  cv::dilate(response, dilated, cv::getStructuringElement(cv::MORPH_RECT, {side, side}), {-1, -1}, 1,
             cv::BORDER_CONSTANT, cv::Scalar(-std::numeric_limits<float>::infinity()));
  int count = 0;
  for (int r = 0; r < response.rows; ++r) {
    const float* v = response.ptr<float>(r);
    const float* d = dilated.ptr<float>(r);
    for (int c = 0; c < response.cols; ++c) {
      if (!(v[c] > threshold) || v[c] < d[c]) continue;
      if (std::abs(c - true_peak.x) <= exclusion_radius && std::abs(r - true_peak.y) <= exclusion_radius) continue;
      ++count;
    }
  }
  return count;
}

}  // namespace tmtrack
