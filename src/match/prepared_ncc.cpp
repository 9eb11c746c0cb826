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

/// Σ templ(y, x) · image(y, x) over one placement, eight columns at a time.
TMTRACK_SIMD_CLONES
double point_correlation(const float* image, std::size_t image_step, const float* templ, int tw, int th) {
  F8 acc = {};
  double tail = 0.0;
  for (int y = 0; y < th; ++y) {
    const float* in = image + y * image_step;
    const float* t = templ + static_cast<std::ptrdiff_t>(y) * tw;
    int x = 0;
    for (; x + kLanes <= tw; x += kLanes) {
      F8 a, b;
      simd::load(a, in + x);
      simd::load(b, t + x);
      acc += a * b;
    }
    for (; x < tw; ++x) tail += static_cast<double>(in[x]) * t[x];
  }
  double sum = tail;
  for (int k = 0; k < kLanes; ++k) sum += acc[k];
  return sum;
}

/// Relative cost of one multiply-add of the direct correlation against one point·log2(points) of a DFT (forward
/// plus inverse, with the spectrum product); measured on this machine's cv::dft (x86-64, AVX2).
constexpr double kDirectCostPerDftCost = 0.06;
/// Template spectra kept per channel (one per DFT size).
constexpr std::size_t kSpectraKept = 3;
/// Spectra and buffers of more points than this (a whole-frame search) are not kept after the call: a template
/// kept per size for a long track would otherwise hold tens of megabytes per whole-frame search it ever made.
constexpr std::size_t kLargestKept = std::size_t{1} << 18;

/// The smallest DFT length ≥ n of the form 2^k·m, m ∈ {1, 3, 5, 9, 15, 25}, 2^k ≥ 4: cv::dft's fastest lengths.
/// Measured for a 2-D forward and inverse pair: 13–16 ns per point at these, 17–26 ns at lengths such as 45, 75,
/// 81, 90, 135 and 243 that cv::getOptimalDFTSize also gives (so 256 costs less than 243).
int dft_length(int n) {
  int best = 0;
  for (const int m : {1, 3, 5, 9, 15, 25}) {
    int length = 4 * m;
    while (length < n) length *= 2;
    if (best == 0 || length < best) best = length;
  }
  return best;
}

/// One row of zero-mean NCC from the cross-correlation with the zero-mean template (`raw`, whose template sums to
/// `templ_sum` as stored), the window sums `s` and sums of squares `q` under each placement, and the template's
/// norm; cv::matchTemplate's rules (TM_CCOEFF_NORMED) where the denominator vanishes or rounding overshoots.
/// `product`: multiply `out` by the clamped NCC instead of storing it.
TMTRACK_SIMD_CLONES
void normalise_row(const float* raw, const double* s, const double* q, double templ_sum, double templ_norm,
                   double inv_area, float* out, int n, bool product) {
  for (int x = 0; x < n; ++x) {
    const double num = raw[x] - templ_sum * s[x] * inv_area;
    const double variance = q[x] - s[x] * s[x] * inv_area;
    const double t = std::sqrt(variance > 0.0 ? variance : 0.0) * templ_norm;
    const double a = std::abs(num);
    double v = 0.0;
    if (a < t) {
      v = num / t;
    } else if (a < t * 1.125) {
      v = num > 0.0 ? 1.0 : -1.0;
    }
    const float f = static_cast<float>(v);
    out[x] = product ? out[x] * std::max(f, 0.0f) : f;  // colour: the product of the clamped channel NCCs
  }
}

}  // namespace

PreparedTemplate::PreparedTemplate(const cv::Mat& templ, Correlation mode) {
  assign(templ, mode);
}

void PreparedTemplate::assign(const cv::Mat& templ, Correlation mode) {
  mode_ = mode;
  used_ = 0;
  const int channels = mode == Correlation::colour ? 3 : 1;
  if (templ.empty() || templ.depth() != CV_8U || templ.channels() != channels) {
    throw Error("PreparedTemplate: expected a non-empty 8-bit template with " + std::to_string(channels) + " channels");
  }
  templ.copyTo(original_);  // into the same buffer when the size is the same
  std::array<cv::Mat, 3> planes;
  if (channels == 1) {
    planes[0] = original_;
  } else {
    cv::split(original_, planes.data());
  }
  channels_.resize(static_cast<std::size_t>(channels));
  for (int c = 0; c < channels; ++c) {
    Channel& ch = channels_[static_cast<std::size_t>(c)];
    ch.spectra.clear();  // a new template: its spectra are computed again when needed
    cv::Scalar mean, stddev;
    cv::meanStdDev(planes[c], mean, stddev);
    ch.used = mode == Correlation::grey || stddev[0] >= kFlatChannelStd;  // as colour_ncc_map's channel_is_flat
    planes[c].convertTo(ch.zero_mean, CV_32F, 1.0, -mean[0]);
    double sum = 0.0;
    const cv::Mat& zero_mean = ch.zero_mean;  // continuous (just allocated)
    const float* zm = zero_mean.ptr<float>();
    const std::size_t count = zero_mean.total();
    std::array<double, 4> part{};  // four independent sums: one chain of dependent additions is 4× slower
    std::size_t i = 0;
    for (; i + 4 <= count; i += 4) {
      for (std::size_t k = 0; k < 4; ++k) part[k] += zm[i + k];
    }
    for (; i < count; ++i) part[0] += zm[i];
    sum = (part[0] + part[1]) + (part[2] + part[3]);
    // The norm from the exact pixels (not the rounded zero-mean floats): Σ T² − (Σ T)² / N, Σ T² in integers.
    std::uint64_t squares = 0;
    for (int y = 0; y < planes[c].rows; ++y) {
      const std::uint8_t* p = planes[c].ptr<std::uint8_t>(y);
      std::uint32_t row = 0;  // at most 255² · cols: exact for any row shorter than 66 000 pixels
      for (int x = 0; x < planes[c].cols; ++x) row += static_cast<std::uint32_t>(p[x]) * p[x];
      squares += row;
    }
    const double n = static_cast<double>(templ.total());
    const double total = mean[0] * n;
    ch.sum = sum;
    ch.norm = std::sqrt(std::max(static_cast<double>(squares) - total * total / n, 0.0));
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
  cv::Mat unkept;
  if (!spectrum) {
    cv::Mat padded = cv::Mat::zeros(dft, CV_32F);
    ch.zero_mean.copyTo(padded(cv::Rect({0, 0}, ch.zero_mean.size())));
    cv::dft(padded, unkept, 0, ch.zero_mean.rows);
    spectrum = &unkept;
    if (static_cast<std::size_t>(dft.area()) <= kLargestKept) {
      if (ch.spectra.size() >= kSpectraKept) ch.spectra.erase(ch.spectra.begin());
      ch.spectra.emplace_back(dft, unkept);
      spectrum = &ch.spectra.back().second;
    }
  }
  cv::dft(padded_[c], spectrum_, 0, padded_for_.height);
  cv::mulSpectrums(spectrum_, *spectrum, product_, 0, true);  // × conj(template): correlation, not convolution
  cv::dft(product_, raw, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, result.height);
}

void PreparedTemplate::cross_correlate_direct(int c, cv::Size result, cv::Mat& raw) {
  const Channel& ch = channels_[static_cast<std::size_t>(c)];
  raw.create(result.height, (result.width + kLanes - 1) / kLanes * kLanes, CV_32F);
  direct_correlation(padded_[c].ptr<float>(), padded_[c].step1(), ch.zero_mean.ptr<float>(), ch.zero_mean.cols,
                     ch.zero_mean.rows, raw.ptr<float>(), raw.step1(), result.width, result.height);
}

void PreparedTemplate::check(const cv::Mat& image, const char* what) const {
  const int channels = static_cast<int>(channels_.size());
  if (empty()) throw Error(std::string(what) + ": no template");
  if (image.empty() || image.depth() != CV_8U || image.channels() != channels || image.cols < original_.cols ||
      image.rows < original_.rows) {
    throw Error(std::string(what) + ": expected an 8-bit image with " + std::to_string(channels) +
                " channels, at least as large as the template");
  }
}

PreparedTemplate::Plan PreparedTemplate::prepare(const cv::Mat& image) {
  const int channels = static_cast<int>(channels_.size());
  const int tw = original_.cols, th = original_.rows;
  Plan plan;
  plan.result = {image.cols - tw + 1, image.rows - th + 1};
  // Direct or in the frequency domain, whichever costs less.
  plan.dft = {dft_length(image.cols), dft_length(image.rows)};
  const double points = static_cast<double>(plan.dft.area());
  const double dft_cost = points * std::log2(points);
  const double direct_cost = kDirectCostPerDftCost * static_cast<double>(plan.result.area()) * tw * th;
  plan.direct = direct_cost < dft_cost;
  plan.channel_cost = std::min(dft_cost, direct_cost);
  const cv::Size padded_size = plan.direct ? cv::Size(image.cols + kLanes, image.rows) : plan.dft;
  if (padded_[0].size() != padded_size || padded_for_ != image.size()) {
    for (int c = 0; c < channels; ++c) {
      padded_[c].create(padded_size, CV_32F);
      padded_[c].setTo(0.0);
    }
    padded_for_ = image.size();
  }
  // The channels as float into the padded buffers, in one pass.
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* in = image.ptr<std::uint8_t>(y);
    if (channels == 1) {
      float* out = padded_[0].ptr<float>(y);
      for (int x = 0; x < image.cols; ++x) out[x] = static_cast<float>(in[x]);
    } else {
      float* b = padded_[0].ptr<float>(y);
      float* g = padded_[1].ptr<float>(y);
      float* r = padded_[2].ptr<float>(y);
      for (int x = 0; x < image.cols; ++x) {
        b[x] = static_cast<float>(in[3 * x]);
        g[x] = static_cast<float>(in[3 * x + 1]);
        r[x] = static_cast<float>(in[3 * x + 2]);
      }
    }
  }
  return plan;
}

void PreparedTemplate::channel_ncc(int c, const cv::Mat& image, const Plan& plan, cv::Mat& out, bool product) {
  const int channels = static_cast<int>(channels_.size());
  const int tw = original_.cols, th = original_.rows;
  const cv::Size result = plan.result;
  const Channel& ch = channels_[static_cast<std::size_t>(c)];
  if (plan.direct) {
    cross_correlate_direct(c, result, raw_);
  } else {
    cross_correlate_dft(c, result, plan.dft, raw_);
  }
  // Zero-mean NCC from the sums of the window under each placement (sums over th rows per column, updated row
  // by row, then over tw columns), with cv::matchTemplate's own rules at the limits (TM_CCOEFF_NORMED).
  const double inv_area = 1.0 / (static_cast<double>(tw) * th);
  column_sums_.assign(static_cast<std::size_t>(image.cols), 0);
  column_squares_.assign(static_cast<std::size_t>(image.cols), 0);
  box_sums_.resize(static_cast<std::size_t>(result.width));
  box_squares_.resize(static_cast<std::size_t>(result.width));
  const auto add_rows = [&](int stride) {  // stride: the channel count, a constant per call for the compiler
    for (int y = 0; y < th; ++y) {
      const std::uint8_t* row = image.ptr<std::uint8_t>(y) + c;
      for (int x = 0; x < image.cols; ++x) {
        const int v = row[x * stride];
        column_sums_[x] += v;
        column_squares_[x] += v * v;
      }
    }
  };
  if (channels == 1) {
    add_rows(1);
  } else {
    add_rows(channels);
  }
  for (int y = 0; y < result.height; ++y) {
    if (y > 0) {
      const std::uint8_t* leaving = image.ptr<std::uint8_t>(y - 1) + c;
      const std::uint8_t* entering = image.ptr<std::uint8_t>(y + th - 1) + c;
      const auto update = [&](int stride) {
        for (int x = 0; x < image.cols; ++x) {
          const int a = entering[x * stride], b = leaving[x * stride];
          column_sums_[x] += a - b;
          column_squares_[x] += a * a - b * b;
        }
      };
      if (channels == 1) {
        update(1);
      } else {
        update(channels);
      }
    }
    std::int64_t sum = 0, squares = 0;
    for (int x = 0; x < tw; ++x) {
      sum += column_sums_[x];
      squares += column_squares_[x];
    }
    for (int x = 0; x < result.width; ++x) {
      box_sums_[x] = static_cast<double>(sum);
      box_squares_[x] = static_cast<double>(squares);
      if (x + tw < image.cols) {
        sum += column_sums_[x + tw] - column_sums_[x];
        squares += column_squares_[x + tw] - column_squares_[x];
      }
    }
    normalise_row(raw_.ptr<float>(y), box_sums_.data(), box_squares_.data(), ch.sum, ch.norm, inv_area,
                  out.ptr<float>(y), result.width, product);
  }
}

float PreparedTemplate::point_ncc(int c, const cv::Mat& image, cv::Point at) const {
  const int channels = static_cast<int>(channels_.size());
  const Channel& ch = channels_[static_cast<std::size_t>(c)];
  const int tw = original_.cols, th = original_.rows;
  const double dot =
      point_correlation(padded_[c].ptr<float>(at.y) + at.x, padded_[c].step1(), ch.zero_mean.ptr<float>(), tw, th);
  std::int64_t sum = 0, squares = 0;
  for (int y = 0; y < th; ++y) {
    const std::uint8_t* row = image.ptr<std::uint8_t>(at.y + y) + at.x * channels + c;
    int row_sum = 0, row_squares = 0;
    for (int x = 0; x < tw; ++x) {
      const int v = row[x * channels];
      row_sum += v;
      row_squares += v * v;
    }
    sum += row_sum;
    squares += row_squares;
  }
  const float raw = static_cast<float>(dot);
  const double s = static_cast<double>(sum), q = static_cast<double>(squares);
  float out = 0.0f;
  normalise_row(&raw, &s, &q, ch.sum, ch.norm, 1.0 / (static_cast<double>(tw) * th), &out, 1, false);
  return out;
}

cv::Mat PreparedTemplate::correlate(const cv::Mat& image, int* channels_used) {
  check(image, "PreparedTemplate::correlate");
  if (channels_used) *channels_used = mode_ == Correlation::grey ? 1 : used_;
  cv::Mat response;
  if (flat_grey_) {
    cv::matchTemplate(image, original_, response, cv::TM_CCOEFF_NORMED);
    return response;
  }
  response.create(image.rows - original_.rows + 1, image.cols - original_.cols + 1, CV_32F);
  if (used_ == 0) {
    response.setTo(0.0);
    return response;
  }
  const Plan plan = prepare(image);
  if (mode_ == Correlation::colour) response.setTo(1.0);
  for (int c = 0; c < static_cast<int>(channels_.size()); ++c) {
    if (channels_[static_cast<std::size_t>(c)].used)
      channel_ncc(c, image, plan, response, mode_ == Correlation::colour);
  }
  release_large_buffers();
  return response;
}

void PreparedTemplate::release_large_buffers() {
  if (padded_[0].total() <= kLargestKept) return;
  for (cv::Mat& m : padded_) m.release();
  padded_for_ = {};
  spectrum_.release();
  product_.release();
  raw_.release();
  bound_.release();
}

Peak PreparedTemplate::best(const cv::Mat& image, int* channels_used) {
  check(image, "PreparedTemplate::best");
  if (mode_ == Correlation::grey || used_ <= 1 || flat_grey_) return best_peak(correlate(image, channels_used));
  if (channels_used) *channels_used = used_;
  std::vector<int> order;
  for (int c = 0; c < static_cast<int>(channels_.size()); ++c) {
    if (channels_[static_cast<std::size_t>(c)].used) order.push_back(c);
  }
  const Plan plan = prepare(image);
  // Branch and bound over the channels of the product: each clamped NCC is at most 1, so a placement's product
  // over the channels done so far bounds its final value. The final value at the best placement so far is a lower
  // bound on the peak; only the placements whose bound reaches it can hold the peak, and when they are few the
  // remaining channels are evaluated there alone, directly. The peak and its placement are those of the full
  // product (the first maximum in row-major order, as best_peak finds it).
  cv::Mat& product = bound_;
  product.create(plan.result, CV_32F);
  product.setTo(1.0);
  const double point_cost = 3.0 * kDirectCostPerDftCost * static_cast<double>(original_.total());
  for (std::size_t k = 0; k < order.size(); ++k) {
    channel_ncc(order[k], image, plan, product, true);
    if (k + 1 == order.size()) break;
    // The lower bound: the final value at the best placement of the product so far.
    cv::Point at;
    double bound_max = 0.0;
    cv::minMaxLoc(product, nullptr, &bound_max, nullptr, &at);
    float lower = product.at<float>(at);
    for (std::size_t j = k + 1; j < order.size(); ++j) lower *= std::max(point_ncc(order[j], image, at), 0.0f);
    candidates_.clear();
    for (int y = 0; y < plan.result.height; ++y) {
      const float* b = product.ptr<float>(y);
      for (int x = 0; x < plan.result.width; ++x) {
        if (b[x] >= lower) candidates_.emplace_back(x, y);
      }
    }
    const auto remaining = static_cast<double>(order.size() - k - 1);
    if (static_cast<double>(candidates_.size()) * point_cost * remaining >= plan.channel_cost * remaining) continue;
    Peak p;
    for (const cv::Point& q : candidates_) {
      float v = product.at<float>(q);
      for (std::size_t j = k + 1; j < order.size() && v > 0.0f; ++j) v *= std::max(point_ncc(order[j], image, q), 0.0f);
      if (v > p.value) {
        p.value = v;
        p.location = q;
      }
    }
    release_large_buffers();
    return p;
  }
  const Peak p = best_peak(product);
  release_large_buffers();
  return p;
}

WindowMatch match_in_window(const cv::Mat& image, const cv::Rect& window, PreparedTemplate& templ) {
  if (image.empty() || templ.empty()) throw Error("match_in_window: the image and the template must not be empty");
  WindowMatch m;
  m.window = window & cv::Rect(0, 0, image.cols, image.rows);
  m.channels = templ.mode() == Correlation::colour ? 0 : 1;
  const cv::Size size = templ.size();
  if (m.window.width < size.width || m.window.height < size.height) return m;
  const Peak p = templ.best(image(m.window), &m.channels);
  m.peak = p.value;
  m.score = peak_score(m.peak, m.channels);
  m.box = {static_cast<double>(m.window.x + p.location.x), static_cast<double>(m.window.y + p.location.y),
           static_cast<double>(size.width), static_cast<double>(size.height)};
  return m;
}

}  // namespace tmtrack
