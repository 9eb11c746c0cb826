#include "match/prepared_ncc.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "match/simd.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

/// Eight float lanes (two SSE registers on the x86-64 baseline, one AVX2 register).
using F8 = float __attribute__((vector_size(32)));
constexpr int kLanes = 8;

/// Direct cross-correlation: out(y, x) = Σ templ(ty, tx) · image(y + ty, x + tx) for the `cols` × `rows`
/// placements, eight placements of a row at a time (the image needs kLanes − 1 readable columns past the last
/// placement's window). Four accumulators hide the latency of the additions.
TMTRACK_SIMD_CLONES
void direct_correlation(const float* image, std::size_t image_step, const float* templ, int tw, int th, float* out,
                        std::size_t out_step, int cols, int rows) {
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; x += kLanes) {
      F8 a0 = {}, a1 = {}, a2 = {}, a3 = {};
      for (int ty = 0; ty < th; ++ty) {
        const float* in = image + (y + ty) * image_step + x;
        const float* t = templ + static_cast<std::ptrdiff_t>(ty) * tw;
        int tx = 0;
        for (; tx + 4 <= tw; tx += 4) {
          F8 v0, v1, v2, v3;
          simd::load(v0, in + tx);
          simd::load(v1, in + tx + 1);
          simd::load(v2, in + tx + 2);
          simd::load(v3, in + tx + 3);
          a0 += t[tx] * v0;
          a1 += t[tx + 1] * v1;
          a2 += t[tx + 2] * v2;
          a3 += t[tx + 3] * v3;
        }
        for (; tx < tw; ++tx) {
          F8 v;
          simd::load(v, in + tx);
          a0 += t[tx] * v;
        }
      }
      const F8 sum = (a0 + a1) + (a2 + a3);
      const int n = std::min(kLanes, cols - x);
      float* o = out + y * out_step + x;
      for (int k = 0; k < n; ++k) o[k] = sum[k];
    }
  }
}

/// Relative cost of one multiply-add of the direct correlation against one point·log2(points) of a DFT (forward
/// plus inverse, with the spectrum product); measured on this machine's cv::dft (x86-64, AVX2).
constexpr double kDirectCostPerDftCost = 0.06;
/// Template spectra kept per channel (one per DFT size).
constexpr std::size_t kSpectraKept = 3;

}  // namespace

PreparedTemplate::PreparedTemplate(const cv::Mat& templ, Correlation mode) : mode_(mode) {
  const int channels = mode == Correlation::colour ? 3 : 1;
  if (templ.empty() || templ.depth() != CV_8U || templ.channels() != channels) {
    throw Error("PreparedTemplate: expected a non-empty 8-bit template with " + std::to_string(channels) + " channels");
  }
  original_ = templ.clone();
  std::array<cv::Mat, 3> planes;
  if (channels == 1) {
    planes[0] = original_;
  } else {
    cv::split(original_, planes.data());
  }
  channels_.resize(static_cast<std::size_t>(channels));
  for (int c = 0; c < channels; ++c) {
    Channel& ch = channels_[static_cast<std::size_t>(c)];
    cv::Scalar mean, stddev;
    cv::meanStdDev(planes[c], mean, stddev);
    ch.used = mode == Correlation::grey || stddev[0] >= kFlatChannelStd;  // as colour_ncc_map's channel_is_flat
    planes[c].convertTo(ch.zero_mean, CV_32F, 1.0, -mean[0]);
    double sum = 0.0, squares = 0.0;
    for (int y = 0; y < ch.zero_mean.rows; ++y) {
      const float* p = ch.zero_mean.ptr<float>(y);
      for (int x = 0; x < ch.zero_mean.cols; ++x) sum += p[x];
    }
    // The norm from the exact pixels (not the rounded zero-mean floats): Σ T² − (Σ T)² / N.
    for (int y = 0; y < planes[c].rows; ++y) {
      const std::uint8_t* p = planes[c].ptr<std::uint8_t>(y);
      for (int x = 0; x < planes[c].cols; ++x) squares += static_cast<double>(p[x]) * p[x];
    }
    const double n = static_cast<double>(templ.total());
    const double total = mean[0] * n;
    ch.sum = sum;
    ch.norm = std::sqrt(std::max(squares - total * total / n, 0.0));
    if (ch.used) ++used_;
  }
  // cv::matchTemplate answers a flat grey template with its own convention; it is left to it.
  flat_grey_ = mode == Correlation::grey && channels_[0].norm < 1e-9;
}

void PreparedTemplate::cross_correlate_dft(int c, cv::Size result, cv::Size dft, cv::Mat& raw) {
  Channel& ch = channels_[static_cast<std::size_t>(c)];
  const cv::Mat* spectrum = nullptr;
  for (const auto& [size, s] : ch.spectra) {
    if (size == dft) spectrum = &s;
  }
  if (!spectrum) {
    if (ch.spectra.size() >= kSpectraKept) ch.spectra.erase(ch.spectra.begin());
    cv::Mat padded = cv::Mat::zeros(dft, CV_32F);
    ch.zero_mean.copyTo(padded(cv::Rect({0, 0}, ch.zero_mean.size())));
    cv::Mat s;
    cv::dft(padded, s, 0, ch.zero_mean.rows);
    ch.spectra.emplace_back(dft, s);
    spectrum = &ch.spectra.back().second;
  }
  cv::dft(padded_, spectrum_, 0, padded_for_.height);
  cv::mulSpectrums(spectrum_, *spectrum, product_, 0, true);  // × conj(template): correlation, not convolution
  cv::dft(product_, raw, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, result.height);
}

void PreparedTemplate::cross_correlate_direct(int c, cv::Size result, cv::Mat& raw) {
  const Channel& ch = channels_[static_cast<std::size_t>(c)];
  raw.create(result.height, (result.width + kLanes - 1) / kLanes * kLanes, CV_32F);
  direct_correlation(padded_.ptr<float>(), padded_.step1(), ch.zero_mean.ptr<float>(), ch.zero_mean.cols,
                     ch.zero_mean.rows, raw.ptr<float>(), raw.step1(), result.width, result.height);
}

cv::Mat PreparedTemplate::correlate(const cv::Mat& image, int* channels_used) {
  const int channels = static_cast<int>(channels_.size());
  if (empty()) throw Error("PreparedTemplate::correlate: no template");
  if (image.empty() || image.depth() != CV_8U || image.channels() != channels || image.cols < original_.cols ||
      image.rows < original_.rows) {
    throw Error("PreparedTemplate::correlate: expected an 8-bit image with " + std::to_string(channels) +
                " channels, at least as large as the template");
  }
  if (channels_used) *channels_used = mode_ == Correlation::grey ? 1 : used_;
  cv::Mat response;
  if (flat_grey_) {
    cv::matchTemplate(image, original_, response, cv::TM_CCOEFF_NORMED);
    return response;
  }
  const int tw = original_.cols, th = original_.rows;
  const cv::Size result(image.cols - tw + 1, image.rows - th + 1);
  response.create(result, CV_32F);
  if (used_ == 0) {
    response.setTo(0.0);
    return response;
  }

  // Direct or in the frequency domain, whichever costs less.
  const cv::Size dft(cv::getOptimalDFTSize(image.cols), cv::getOptimalDFTSize(image.rows));
  const double points = static_cast<double>(dft.area());
  const double dft_cost = points * std::log2(points);
  const double direct_cost = kDirectCostPerDftCost * static_cast<double>(result.area()) * tw * th;
  const bool direct = direct_cost < dft_cost;
  const cv::Size padded_size = direct ? cv::Size(image.cols + kLanes, image.rows) : dft;
  if (padded_.size() != padded_size || padded_.type() != CV_32F || padded_for_ != image.size()) {
    padded_.create(padded_size, CV_32F);
    padded_.setTo(0.0);
    padded_for_ = image.size();
  }
  if (channels == 1) {
    planes_[0] = image;
  } else {
    cv::split(image, planes_.data());
  }
  cv::integral(image, sum_, sqsum_, CV_32S, CV_64F);

  const double inv_area = 1.0 / (static_cast<double>(tw) * th);
  if (mode_ == Correlation::colour) response.setTo(1.0);
  cv::Mat pixels = padded_(cv::Rect({0, 0}, image.size()));
  for (int c = 0; c < channels; ++c) {
    const Channel& ch = channels_[static_cast<std::size_t>(c)];
    if (!ch.used) continue;
    planes_[c].convertTo(pixels, CV_32F);
    if (direct) {
      cross_correlate_direct(c, result, raw_);
    } else {
      cross_correlate_dft(c, result, dft, raw_);
    }
    // Zero-mean NCC from the window's sums, with cv::matchTemplate's own rules at the limits (TM_CCOEFF_NORMED).
    cv::Mat& out = mode_ == Correlation::grey ? response : normalised_;
    out.create(result, CV_32F);
    for (int y = 0; y < result.height; ++y) {
      const int* s0 = sum_.ptr<int>(y);
      const int* s1 = sum_.ptr<int>(y + th);
      const double* q0 = sqsum_.ptr<double>(y);
      const double* q1 = sqsum_.ptr<double>(y + th);
      const float* r = raw_.ptr<float>(y);
      float* o = out.ptr<float>(y);
      for (int x = 0; x < result.width; ++x) {
        const int i0 = x * channels + c, i1 = (x + tw) * channels + c;
        const double s = static_cast<double>(s1[i1] - s1[i0] - s0[i1] + s0[i0]);
        const double s2 = q1[i1] - q1[i0] - q0[i1] + q0[i0];
        double num = r[x] - ch.sum * s * inv_area;
        const double t = std::sqrt(std::max(s2 - s * s * inv_area, 0.0)) * ch.norm;
        if (std::abs(num) < t) {
          num /= t;
        } else if (std::abs(num) < t * 1.125) {
          num = num > 0 ? 1.0 : -1.0;
        } else {
          num = 0.0;
        }
        o[x] = static_cast<float>(num);
      }
    }
    if (mode_ == Correlation::colour) {
      for (int y = 0; y < result.height; ++y) {
        const float* n = normalised_.ptr<float>(y);
        float* o = response.ptr<float>(y);
        for (int x = 0; x < result.width; ++x) o[x] *= std::max(n[x], 0.0f);
      }
    }
  }
  return response;
}

WindowMatch match_in_window(const cv::Mat& image, const cv::Rect& window, PreparedTemplate& templ) {
  if (image.empty() || templ.empty()) throw Error("match_in_window: the image and the template must not be empty");
  WindowMatch m;
  m.window = window & cv::Rect(0, 0, image.cols, image.rows);
  m.channels = templ.mode() == Correlation::colour ? 0 : 1;
  const cv::Size size = templ.size();
  if (m.window.width < size.width || m.window.height < size.height) return m;
  m.response = templ.correlate(image(m.window), &m.channels);
  const Peak p = best_peak(m.response);
  m.peak = p.value;
  m.score = peak_score(m.peak, m.channels);
  m.box = {static_cast<double>(m.window.x + p.location.x), static_cast<double>(m.window.y + p.location.y),
           static_cast<double>(size.width), static_cast<double>(size.height)};
  return m;
}

}  // namespace tmtrack
