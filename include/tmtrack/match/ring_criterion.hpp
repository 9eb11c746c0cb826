#pragma once
/// @file
/// The rotation-invariant ring matching criterion (Cai et al. 2015, Section 2.1, Eq. (2)–(8)), as tmtrack implements
/// it. Derivation, rationale and measurements in docs/ring-criterion.md.
///
/// Eq. (2) as printed is identically zero: Σ_j (A_j − A_im) over ring i vanishes because A_im is that ring's mean.
/// Its pixel-wise sibling, Eq. (6), is not rotation-invariant: a rotation permutes the pixels of a ring. What is
/// invariant is any statistic of a ring that ignores where on the ring a value sits. Per ring i and per channel
/// (grey value for M_o, Eq. (3); gradient modulus of Eq. (4)–(5) for M_g, Eq. (7)) tmtrack compares
///   - the ring mean relative to the disc: μ̂_i = (mean_{j∈i} v_j − m) / s,
///   - the magnitude of the ring's first angular Fourier coefficient: â_i = |Σ_{j∈i} v_j·e^{iφ_j}| / (N_i·s),
///     φ_j the polar angle of pixel j about the centre. A rotation by θ multiplies Σ v_j e^{iφ_j} by e^{iθ}, so its
///     magnitude is unchanged; it tells a ring whose bright side is concentrated (a "dipole") from one whose values
///     are spread evenly, which the mean cannot,
/// with m the disc mean and s the channel's scale: the disc standard deviation for grey values, the disc mean for
/// the gradient modulus (which an offset does not change, so dividing by its magnitude — NSAD's idea — is enough).
/// Absolute differences are summed over rings with weights w_i = √N_i / Σ_k √N_k (`RingWeighting`):
///     M_c = Σ_i w_i · ( |μ̂_i(A) − μ̂_i(B)| + |â_i(A) − â_i(B)| ),   M_h = W1·M_o + W2·M_g   (Eq. (8)).
/// Where NSAD (Eq. (1)) divides a difference by the brightness max(A, B), this divides by each patch's own scale,
/// which makes the criterion invariant to a gain g > 0 as well as an offset o (B = g·A + o). M_h is a dimensionless
/// cost ≥ 0: 0 for B = g·A + o, typically 0.02–0.15 for the same target seen rotated or noisy, 0.2–0.5 for clutter.
///
/// The paper's pixel-wise form of Eq. (6) on both channels stays available as `RingCriterion::ring_pixel_nsad`.

#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/params.hpp"
#include "tmtrack/match/rings.hpp"

namespace tmtrack {

/// Which form of the ring criterion compares a template with a candidate.
enum class RingCriterion {
  ring_statistics,  ///< per-ring order-free statistics (rotation-invariant), the default
  ring_pixel_nsad,  ///< the paper's printed form of Eq. (6), pixel by pixel within each ring (not rotation-invariant)
};
template <>
std::span<const std::string_view> enum_names<RingCriterion>();

/// How the gradient g of Eq. (4) is computed before its modulus (Eq. (5)).
enum class GradientOperator {
  /// Eq. (4) as printed: g = (I(x+1,y) − I(x−1,y), I(x,y+1) − I(x,y−1)).
  central_difference,
  /// Eq. (4) on the image smoothed by [1 2 1]/4 across the derivative (Sobel / 4, same units): its modulus is
  /// closer to isotropic, so a rotated target keeps its gradient ring statistics better (the default).
  sobel,
};
template <>
std::span<const std::string_view> enum_names<GradientOperator>();

/// How the rings' terms are weighted in M_c (normalised to sum to 1).
enum class RingWeighting {
  /// w_i ∝ √N_i: between area weights (which drown the discriminative inner rings) and uniform ones (which
  /// over-weight the noisy innermost rings); docs/ring-criterion.md has the measurements. The default.
  sqrt_pixels,
  /// w_i ∝ N_i: every disc pixel counts once, as in Eq. (2)–(3) and (6)–(7), where each ring's term is a sum over
  /// its N_i pixels and M_o, M_g sum the rings' terms unweighted (`dtm.preset=paper`).
  pixels,
};
template <>
std::span<const std::string_view> enum_names<RingWeighting>();

/// Parameters of the ring criterion. Defaults are the ones `dtm` uses.
struct RingCriterionParams {
  /// Criterion form. Typical: ring_statistics.
  RingCriterion criterion = RingCriterion::ring_statistics;
  /// W1 of Eq. (8): weight of the grey-value criterion M_o, ≥ 0 (W1 + W2 > 0). Typical 0.7.
  double grey_weight = 0.7;
  /// W2 of Eq. (8): weight of the gradient-modulus criterion M_g, ≥ 0. Typical 0.3 (the modulus is noisier).
  double gradient_weight = 0.3;
  /// Compare the rings' first angular harmonic magnitudes â_i as well as their means μ̂_i (ring_statistics only).
  /// Off: means only — faster, but about half as discriminative in clutter.
  bool ring_dipole = true;
  /// Gradient operator for Eq. (4). Typical: sobel.
  GradientOperator gradient = GradientOperator::sobel;
  /// The rings' weights w_i in M_c (ring_statistics only). Typical: sqrt_pixels.
  RingWeighting ring_weights = RingWeighting::sqrt_pixels;

  /// Throws `Error` naming the field when a value is out of range.
  void validate() const;
};

/// The smallest scale s a channel is normalised by (grey levels); flatter patches are treated as having this scale,
/// so a flat patch has all-zero statistics instead of dividing by zero.
inline constexpr double kRingMinContrast = 1e-3;

/// How a channel's ring statistics are made gain-invariant.
enum class RingNormalisation {
  standardised,  ///< (· − disc mean) / disc standard deviation: offset and gain (grey values)
  relative,      ///< (· − disc mean) / disc mean: gain (non-negative quantities an offset leaves alone: gradients)
};

/// The gradient modulus of Eq. (4)–(5) for the pixels of `region` of `grey` (CV_8UC1 or CV_32FC1). Neighbours
/// outside `region` are read from `grey` where they exist; outside the image the edge pixel is repeated.
/// Returned as CV_8UC1 in units of √2 grey levels, round(√(gx² + gy²) / √2), so the range 0..255·√2 maps onto
/// 0..255 exactly; the ring statistics of both template and candidates use this quantised channel.
cv::Mat gradient_magnitude(const cv::Mat& grey, const cv::Rect& region,
                           GradientOperator op = GradientOperator::sobel);

/// Order-free statistics of one channel of a patch, per ring (see the file comment).
struct RingChannelProfile {
  std::vector<double> mean;    ///< μ̂_i = (ring mean − disc mean) / s
  std::vector<double> dipole;  ///< â_i = |Σ_{j∈i} v_j e^{iφ_j}| / (N_i · s)
};

/// The rotation-invariant description of an N×N patch: both channels' ring profiles.
struct RingProfile {
  RingChannelProfile grey;
  RingChannelProfile gradient;
};

/// The profile of one N×N channel (CV_8UC1 or CV_32FC1) in the ring layout's geometry.
RingChannelProfile ring_channel_profile(const RingLayout& layout, const cv::Mat& channel,
                                        RingNormalisation normalisation);

/// The profile of the N×N square of `grey` at `top_left`: grey values standardised, the gradient (from
/// `gradient_magnitude`, so neighbours outside the square are used where they exist) relative.
RingProfile ring_profile(const RingLayout& layout, const cv::Mat& grey, cv::Point top_left,
                         GradientOperator op = GradientOperator::sobel);

/// The weights w_i of the rings, summing to 1: √N_i / Σ_k √N_k (`sqrt_pixels`) or N_i / Σ_k N_k (`pixels`).
std::vector<double> ring_weights(const RingLayout& layout, RingWeighting weighting = RingWeighting::sqrt_pixels);

/// M_c = Σ_i w_i·(|a.mean_i − b.mean_i| + |a.dipole_i − b.dipole_i|) (the dipole term only when `dipole`):
/// M_o (Eq. (3)) on the grey channel, M_g (Eq. (7)) on the gradient channel, in tmtrack's invariant form.
double ring_channel_cost(const RingLayout& layout, const RingChannelProfile& a, const RingChannelProfile& b,
                         bool dipole, RingWeighting weighting = RingWeighting::sqrt_pixels);

/// M_h = W1·M_o + W2·M_g, Cai et al. 2015, Eq. (8), between two profiles (criterion `ring_statistics`).
double ring_cost(const RingLayout& layout, const RingProfile& a, const RingProfile& b,
                 const RingCriterionParams& params);

/// The pixel-wise ring NSAD of Eq. (6) on one channel: Σ_i Σ_{j∈ring i} |(A_j − A_im) − (B_j − B_im)| /
/// max(A_j, B_j, kNsadMinDenominator), with A_im, B_im the ring means. Both N×N, CV_8UC1 or CV_32FC1.
double ring_pixel_nsad(const RingLayout& layout, const cv::Mat& a, const cv::Mat& b);

}  // namespace tmtrack
