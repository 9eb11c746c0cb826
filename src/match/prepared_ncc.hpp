#pragma once
// Internal: zero-mean NCC of one template matched many times (the trackers' per-frame matching). Computes what
// `correlation_map` computes — grey NCC, or the colour product of the clamped per-channel NCCs (Mishra et al. 2013,
// III-C) — equal to it up to float rounding, but with what depends on the template alone computed once: the
// zero-mean template, its norm, which colour channels are flat, and its spectrum for each DFT size it meets
// (`cv::matchTemplate` recomputes all of these on every call). The cross-correlation is computed in the frequency
// domain for large searches and directly (8 placements at a time) for small ones, whichever costs less; the
// window's sums come from one integral image of all its channels.

#include <array>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "tmtrack/match/ncc.hpp"

namespace tmtrack {

class PreparedTemplate {
 public:
  PreparedTemplate() = default;
  /// `templ`: non-empty, 8-bit, one channel for `Correlation::grey`, three for `Correlation::colour` (throws `Error`
  /// otherwise).
  PreparedTemplate(const cv::Mat& templ, Correlation mode);
  /// As constructing it anew for `templ`, keeping the per-call buffers (a template replaced every frame).
  void assign(const cv::Mat& templ, Correlation mode);

  [[nodiscard]] bool empty() const { return original_.empty(); }
  [[nodiscard]] cv::Size size() const { return original_.size(); }
  [[nodiscard]] Correlation mode() const { return mode_; }

  /// `correlation_map(image, template, mode, channels_used)`, up to float rounding. `image`: 8-bit with the
  /// mode's channel count, at least the template's size (throws `Error` otherwise). CV_32F, newly allocated.
  cv::Mat correlate(const cv::Mat& image, int* channels_used);

  /// `best_peak(correlate(image, channels_used))` — the peak and its placement — without computing the whole
  /// colour product where a bound shows it cannot hold the peak (see the .cpp).
  Peak best(const cv::Mat& image, int* channels_used);

 private:
  struct Channel {
    cv::Mat zero_mean;  // CV_32F, the channel minus its mean
    double sum = 0.0;   // Σ of zero_mean as stored (≈ 0; corrects the numerator for its rounding)
    double norm = 0.0;  // sqrt(Σ (T − mean)²)
    bool used = false;  // colour: not flat (kFlatChannelStd); grey: always
    // DFT of zero_mean zero-padded to each DFT size met lately (CCS packed): the search window's and the wider
    // second search's.
    std::vector<std::pair<cv::Size, cv::Mat>> spectra;
  };

  struct Plan {
    cv::Size result;            // placements
    cv::Size dft;               // DFT size, when not direct
    bool direct = false;        // direct cross-correlation (else in the frequency domain)
    double channel_cost = 0.0;  // estimated cost of one channel's map (DFT cost units)
  };
  void check(const cv::Mat& image, const char* what) const;
  /// Chooses the method and copies the image's channels, as float, into the padded buffers.
  Plan prepare(const cv::Mat& image);
  /// Channel c's NCC map into `out` (stored, or with `product` multiplied in after clamping to ≥ 0).
  void channel_ncc(int c, const cv::Mat& image, const Plan& plan, cv::Mat& out, bool product);
  /// Channel c's NCC at one placement, directly (after `prepare`).
  [[nodiscard]] float point_ncc(int c, const cv::Mat& image, cv::Point at) const;
  void cross_correlate_dft(int c, cv::Size result, cv::Size dft, cv::Mat& raw);
  /// Frees the per-call buffers after a search larger than the ones worth keeping (a whole-frame search).
  void release_large_buffers();
  void cross_correlate_direct(int c, cv::Size result, cv::Mat& raw);

  cv::Mat original_;
  Correlation mode_ = Correlation::grey;
  std::vector<Channel> channels_;
  int used_ = 0;
  bool flat_grey_ = false;  // a flat grey template: cv::matchTemplate's own convention applies (not prepared)

  // Per-call buffers, kept to avoid reallocations.
  std::array<cv::Mat, 3> padded_;  // each channel as float, zero-padded (DFT size, or + 8 columns for direct)
  cv::Size padded_for_;            // the image size whose pixels padded_ last held (their padding is zero)
  cv::Mat spectrum_, product_;     // image spectrum and its product with the template's
  cv::Mat raw_;                    // cross-correlation of one channel
  cv::Mat bound_;                  // best(): the product over the channels done so far
  std::vector<cv::Point> candidates_;
  std::vector<int> column_sums_, column_squares_;  // one channel's sums over the template's height, per column
  std::vector<double> box_sums_, box_squares_;     // and over its width: the window under each placement of a row
};

/// `match_in_window(image, window, templ, mode)` with a prepared template (the template's own mode), except that
/// `response` is left empty.
WindowMatch match_in_window(const cv::Mat& image, const cv::Rect& window, PreparedTemplate& templ);

}  // namespace tmtrack
