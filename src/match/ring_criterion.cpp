#include "tmtrack/match/ring_criterion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <string>

#include "match/gradient.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/similarity.hpp"

namespace tmtrack {

template <>
std::span<const std::string_view> enum_names<RingCriterion>() {
  static constexpr std::array<std::string_view, 2> names = {"ring_statistics", "ring_pixel_nsad"};
  return names;
}

template <>
std::span<const std::string_view> enum_names<GradientOperator>() {
  static constexpr std::array<std::string_view, 2> names = {"central_difference", "sobel"};
  return names;
}

template <>
std::span<const std::string_view> enum_names<RingWeighting>() {
  static constexpr std::array<std::string_view, 2> names = {"sqrt_pixels", "pixels"};
  return names;
}

void RingCriterionParams::validate() const {
  require(grey_weight >= 0.0, "grey_weight", grey_weight, ">= 0");
  require(gradient_weight >= 0.0, "gradient_weight", gradient_weight, ">= 0");
  require(grey_weight + gradient_weight > 0.0, "grey_weight + gradient_weight", grey_weight + gradient_weight,
          "> 0");
}

namespace {

void check_grey(const cv::Mat& m, const char* what) {
  if (m.empty() || m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_32F)) {
    throw Error(std::string(what) + ": expected a non-empty single-channel CV_8U or CV_32F image");
  }
}

void check_square(const RingLayout& layout, const cv::Mat& m, const char* what) {
  check_grey(m, what);
  if (m.cols != layout.size() || m.rows != layout.size()) {
    throw Error(std::string(what) + ": expected a " + std::to_string(layout.size()) + "x" +
                std::to_string(layout.size()) + " patch, got " + std::to_string(m.cols) + "x" +
                std::to_string(m.rows));
  }
}

double value_at(const cv::Mat& m, int x, int y) {
  return m.depth() == CV_8U ? static_cast<double>(m.at<std::uint8_t>(y, x)) : static_cast<double>(m.at<float>(y, x));
}

}  // namespace

cv::Mat gradient_magnitude(const cv::Mat& grey, const cv::Rect& region, GradientOperator op) {
  check_grey(grey, "gradient_magnitude");
  if ((region & cv::Rect(0, 0, grey.cols, grey.rows)) != region || region.area() == 0) {
    throw Error("gradient_magnitude: the region must be a non-empty rectangle inside the image");
  }
  cv::Mat levels(region.size(), CV_16UC1);
  detail::gradient_levels(grey, region, op, levels.ptr<std::uint16_t>(0),
                          static_cast<std::ptrdiff_t>(levels.step1()));
  cv::Mat out;
  levels.convertTo(out, CV_8U);
  return out;
}

RingChannelProfile ring_channel_profile(const RingLayout& layout, const cv::Mat& channel,
                                        RingNormalisation normalisation) {
  check_square(layout, channel, "ring_channel_profile");
  const int rings = layout.ring_count();
  const double centre = (layout.size() - 1) / 2.0;
  std::vector<double> sum(static_cast<std::size_t>(rings), 0.0);
  std::vector<std::complex<double>> harmonic(static_cast<std::size_t>(rings));
  double total = 0.0, total_sq = 0.0;
  for (int k = 0; k < rings; ++k) {
    const auto i = static_cast<std::size_t>(k);
    for (const cv::Point& p : layout.ring_pixels(k)) {
      const double v = value_at(channel, p.x, p.y);
      const double dx = p.x - centre, dy = p.y - centre;
      const double d = std::hypot(dx, dy);
      sum[i] += v;
      if (d > 0.0) harmonic[i] += v * std::complex<double>(dx / d, dy / d);
      total_sq += v * v;
    }
    total += sum[i];
  }
  const double n = layout.disc_pixel_count();
  const double mean = total / n;
  const double spread = normalisation == RingNormalisation::standardised
                            ? std::sqrt(std::max(total_sq / n - mean * mean, 0.0))
                            : mean;
  const double contrast = std::max(spread, kRingMinContrast);
  RingChannelProfile profile;
  profile.mean.resize(static_cast<std::size_t>(rings));
  profile.dipole.resize(static_cast<std::size_t>(rings));
  for (int k = 0; k < rings; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double nk = layout.ring_pixel_count(k);
    profile.mean[i] = (sum[i] / nk - mean) / contrast;
    profile.dipole[i] = std::abs(harmonic[i]) / (nk * contrast);
  }
  return profile;
}

RingProfile ring_profile(const RingLayout& layout, const cv::Mat& grey, cv::Point top_left, GradientOperator op) {
  check_grey(grey, "ring_profile");
  const cv::Rect square(top_left, cv::Size(layout.size(), layout.size()));
  if ((square & cv::Rect(0, 0, grey.cols, grey.rows)) != square) {
    throw Error("ring_profile: the " + std::to_string(layout.size()) + "x" + std::to_string(layout.size()) +
                " square at (" + std::to_string(top_left.x) + "," + std::to_string(top_left.y) +
                ") is not inside the image");
  }
  return {ring_channel_profile(layout, grey(square), RingNormalisation::standardised),
          ring_channel_profile(layout, gradient_magnitude(grey, square, op), RingNormalisation::relative)};
}

std::vector<double> ring_weights(const RingLayout& layout, RingWeighting weighting) {
  std::vector<double> w(static_cast<std::size_t>(layout.ring_count()));
  double total = 0.0;
  for (int k = 0; k < layout.ring_count(); ++k) {
    const auto pixels = static_cast<double>(layout.ring_pixel_count(k));
    w[static_cast<std::size_t>(k)] = weighting == RingWeighting::pixels ? pixels : std::sqrt(pixels);
    total += w[static_cast<std::size_t>(k)];
  }
  for (double& v : w) v /= total;
  return w;
}

double ring_channel_cost(const RingLayout& layout, const RingChannelProfile& a, const RingChannelProfile& b,
                         bool dipole, RingWeighting weighting) {
  const auto rings = static_cast<std::size_t>(layout.ring_count());
  if (a.mean.size() != rings || b.mean.size() != rings || a.dipole.size() != rings || b.dipole.size() != rings) {
    throw Error("ring_channel_cost: profiles do not match the layout's " + std::to_string(rings) + " rings");
  }
  const std::vector<double> w = ring_weights(layout, weighting);
  double cost = 0.0;
  for (std::size_t k = 0; k < rings; ++k) {
    double e = std::abs(a.mean[k] - b.mean[k]);
    if (dipole) e += std::abs(a.dipole[k] - b.dipole[k]);
    cost += w[k] * e;
  }
  return cost;
}

double ring_cost(const RingLayout& layout, const RingProfile& a, const RingProfile& b,
                 const RingCriterionParams& params) {
  return params.grey_weight * ring_channel_cost(layout, a.grey, b.grey, params.ring_dipole, params.ring_weights) +
         params.gradient_weight *
             ring_channel_cost(layout, a.gradient, b.gradient, params.ring_dipole, params.ring_weights);
}

double ring_pixel_nsad(const RingLayout& layout, const cv::Mat& a, const cv::Mat& b) {
  check_square(layout, a, "ring_pixel_nsad");
  check_square(layout, b, "ring_pixel_nsad");
  double cost = 0.0;
  for (int k = 0; k < layout.ring_count(); ++k) {
    const auto pixels = layout.ring_pixels(k);
    double ma = 0.0, mb = 0.0;
    for (const cv::Point& p : pixels) {
      ma += value_at(a, p.x, p.y);
      mb += value_at(b, p.x, p.y);
    }
    ma /= static_cast<double>(pixels.size());
    mb /= static_cast<double>(pixels.size());
    for (const cv::Point& p : pixels) {
      const double va = value_at(a, p.x, p.y);
      const double vb = value_at(b, p.x, p.y);
      cost += std::abs((va - ma) - (vb - mb)) / std::max({va, vb, kNsadMinDenominator});
    }
  }
  return cost;
}

}  // namespace tmtrack
