#pragma once
/// @file
/// Fast search of the ring criterion (ring_criterion.hpp) over a set of candidate positions: exhaustive, or the
/// coarse-to-fine strategy of Cai et al. 2015, Section 2.2, with sub-pixel refinement.
///
/// Every acceleration is exact — it changes how fast the minimum is found, not which position wins:
/// - the gradient modulus is computed once per search, only over the searched region;
/// - ring sums are accumulated for 16 candidate positions at once (16-bit lanes, SIMD, AVX2 where the CPU has it);
/// - disc mean and contrast come from per-row prefix sums (two look-ups per disc row);
/// - the mean part of the cost, Σ w_i·|Δμ̂_i|, is a lower bound of the full cost, and it grows ring by ring:
///   a block of positions whose partial cost already exceeds the best cost found is abandoned (early
///   termination), and the dipole part is computed only for positions whose mean part beats the best so far.
/// The result equals a brute-force evaluation of `cost_at` over the same positions (up to float rounding).

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/match/ring_criterion.hpp"

namespace tmtrack {

/// How the candidate positions are visited.
enum class SearchStrategy {
  exhaustive,      ///< every position, one pixel apart
  coarse_to_fine,  ///< Cai et al. 2015, Section 2.2: a grid of step N, then one-pixel steps around the best ones
};
template <>
std::span<const std::string_view> enum_names<SearchStrategy>();

/// The square of one-pixel steps around each coarse minimum (`SearchStrategy::coarse_to_fine`), for a grid of step N.
enum class FineSquare {
  /// ±N around the coarse minimum: (2N+1)² positions, every position of the neighbouring grid cells (the default).
  two_steps,
  /// Section 2.2 as printed, "a square region whose center is (x_c, y_c) and side length is N": ±⌊N/2⌋ around
  /// it, the positions nearer to it than to any other grid point ((N+1)² for an even N, N² for an odd one).
  one_step,
};
template <>
std::span<const std::string_view> enum_names<FineSquare>();

/// Options of one search.
struct SearchOptions {
  /// Typical: exhaustive in the candidate window R_c, coarse_to_fine over a whole frame.
  SearchStrategy strategy = SearchStrategy::exhaustive;
  /// The coarse step N of Section 2.2 in pixels (the paper: 5–50), ≥ 1; 0 picks `automatic_coarse_step(size)`.
  int coarse_step = 0;
  /// How many distinct coarse minima (at least one step apart) get the fine search, ≥ 1. The paper refines one;
  /// a few more make the full-frame search robust when the target falls between grid points. Typical 5.
  int coarse_candidates = 5;
  /// The fine search's square around each refined coarse minimum. Typical two_steps.
  FineSquare fine_square = FineSquare::two_steps;
  /// Refine the best position by a parabola through the costs at x−1, x, x+1 (and y−1, y, y+1). Beyond the paper.
  bool subpixel = true;
  /// Also read the rotation of the template at the best position (`MatchResult::rotation`, see
  /// `RingMatcher::rotation_at`) from the search's own buffers: a few microseconds instead of a second pass.
  bool rotation = false;
  /// How many distinct minima `RingMatcher::search_minima` returns at most (pairwise more than N/2 apart along
  /// some axis), ≥ 1. `search` returns the first.
  int matches = 1;

  /// Throws `Error` naming the field when a value is out of range.
  void validate() const;
};

/// The coarse step `SearchOptions::coarse_step = 0` stands for: max(2, round(size / 8)) — 4 for 35×35, 8 for 60×60.
int automatic_coarse_step(int size);

/// The outcome of a search.
struct MatchResult {
  /// False when no candidate position fits the image (then the other fields except the counts are meaningless).
  bool found = false;
  /// Best integer position: top-left corner of the N×N square.
  cv::Point top_left{0, 0};
  /// Centre of the best square, sub-pixel when refined, in continuous 0-based coordinates (box.hpp): the square at
  /// `top_left` has centre (x + N/2, y + N/2).
  Point centre = kNoPoint;
  /// M_h at `top_left`, the minimum over the visited positions.
  double cost = std::numeric_limits<double>::quiet_NaN();
  /// With `SearchOptions::rotation`: `RingMatcher::rotation_at` at `top_left` (degrees; NaN without it or when the
  /// rings carry no phase).
  double rotation = std::numeric_limits<double>::quiet_NaN();
  /// Number of positions visited (coarse grid plus fine squares).
  int positions = 0;
  /// Number of positions whose full cost was computed (the rest were excluded by the lower bound).
  int evaluated = 0;
};

/// True when two matches of an N×N template (`size` = N) are the same place: their squares at most N/2 apart
/// along both axes. `RingMatcher::search_minima`'s minima are pairwise not the same place.
[[nodiscard]] bool same_place(const MatchResult& a, const MatchResult& b, int size);

/// The N×N square at `top_left` of `grey` (CV_8UC1 or CV_32FC1) with a one-pixel margin, as CV_32FC1
/// (N+2)×(N+2): the form `RingMatcher::set_template` takes. Outside the image the edge pixel is repeated.
cv::Mat patch_with_margin(const cv::Mat& grey, cv::Point top_left, int size);

/// Matches one N×N template by the ring criterion. Holds scratch buffers: not thread-safe, cheap to reuse.
class RingMatcher {
 public:
  /// Throws `Error` for `size` < kMinRingTemplateSize or invalid `params`.
  explicit RingMatcher(int size, const RingCriterionParams& params = {});
  ~RingMatcher();
  RingMatcher(RingMatcher&&) noexcept;
  RingMatcher& operator=(RingMatcher&&) noexcept;

  [[nodiscard]] const RingLayout& layout() const;
  [[nodiscard]] const RingCriterionParams& params() const;

  /// Sets the template from an (N+2)×(N+2) patch (CV_8UC1 or CV_32FC1): the N×N square and a one-pixel margin
  /// the gradient of its border pixels needs. See `patch_with_margin`.
  void set_template(const cv::Mat& patch);
  [[nodiscard]] bool has_template() const;
  /// The template's ring profile (ring_statistics criterion).
  [[nodiscard]] const RingProfile& template_profile() const;

  /// The criterion between the template and the N×N square of `grey` at `top_left` (which must fit the image).
  double cost_at(const cv::Mat& grey, cv::Point top_left);

  /// The angle in degrees (counter-clockwise, the convention of cv::getRotationMatrix2D) by which the template
  /// appears rotated in the N×N square of `grey` at `top_left`: a rotation by α multiplies each ring's first
  /// harmonic Σ v_j e^{iφ_j} by e^{−iα} (φ measured with y pointing down), so α = −arg Σ_c W_c Σ_k w_k F_k·F̄_k(T)
  /// with both harmonics normalised as in the criterion. NaN when the rings carry no phase (a flat patch).
  /// Beyond the paper: `dtm` turns a match back to the template's orientation by it before verifying and blending
  /// (from `SearchOptions::rotation`, which reads the same number during the search). Throws `Error` without a
  /// template, for a bad image, or when the square does not fit.
  double rotation_at(const cv::Mat& grey, cv::Point top_left);

  /// The minimum of the criterion over the top-left positions in `positions` that keep the square inside `grey`.
  /// `hint`, when given and inside the positions, is evaluated first (e.g. the predicted position): a good first
  /// bound lets the early termination discard more. Throws `Error` without a template or for a bad image.
  MatchResult search(const cv::Mat& grey, const cv::Rect& positions, const SearchOptions& options = {},
                     std::optional<cv::Point> hint = std::nullopt);

  /// The `SearchOptions::matches` lowest distinct minima of the same search, cheapest first (each with its own
  /// sub-pixel centre and rotation; the counts are the search's): the runners-up let a caller check that the best
  /// is clearly better than the rest. One result with `found = false` when no position fits.
  std::vector<MatchResult> search_minima(const cv::Mat& grey, const cv::Rect& positions, const SearchOptions& options,
                                         std::optional<cv::Point> hint = std::nullopt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tmtrack
