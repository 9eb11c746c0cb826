#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../support/clutter.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/ring_criterion.hpp"
#include "tmtrack/match/ring_matcher.hpp"
#include "tmtrack/match/rings.hpp"
#include "tmtrack/match/similarity.hpp"

namespace tmtrack {
namespace {

using testing::clutter;
using testing::rotated;
using testing::with_noise;

// ---------------------------------------------------------------------------------------------------------------
// Similarity functions (Eq. (1) and its classic siblings), hand-computed.

const cv::Mat kA = (cv::Mat_<std::uint8_t>(2, 2) << 10, 20, 30, 40);
const cv::Mat kB = (cv::Mat_<std::uint8_t>(2, 2) << 12, 18, 33, 40);

TEST(Similarity, SadAndSsdHandComputed) {
  EXPECT_DOUBLE_EQ(sad(kA, kB), 2.0 + 2.0 + 3.0 + 0.0);
  EXPECT_DOUBLE_EQ(ssd(kA, kB), 4.0 + 4.0 + 9.0 + 0.0);
  EXPECT_DOUBLE_EQ(sad(kA, kA), 0.0);
}

TEST(Similarity, NsadHandComputed) {
  // A_m = 25, B_m = 25.75; each term |(A − A_m) − (B − B_m)| / max(A, B).
  const double expected = 1.25 / 12.0 + 2.75 / 20.0 + 2.25 / 33.0 + 0.75 / 40.0;
  EXPECT_NEAR(nsad(kA, kB), expected, 1e-12);
  // Mixed input types give the same value.
  cv::Mat bf;
  kB.convertTo(bf, CV_32F);
  EXPECT_NEAR(nsad(kA, bf), expected, 1e-12);
}

TEST(Similarity, NsadIgnoresAnOffsetAndDividesByOneWhereBothPixelsAreBlack) {
  EXPECT_NEAR(nsad(kA, kA + cv::Scalar(7)), 0.0, 1e-12);
  // A_m = 5, B_m = 10: the black pair contributes |(0 − 5) − (0 − 10)| / 1, the other |5 − 10| / 20.
  const cv::Mat a = (cv::Mat_<std::uint8_t>(1, 2) << 0, 10);
  const cv::Mat b = (cv::Mat_<std::uint8_t>(1, 2) << 0, 20);
  EXPECT_NEAR(nsad(a, b), 5.0 / kNsadMinDenominator + 5.0 / 20.0, 1e-12);
}

TEST(Similarity, ZnccHandComputed) {
  // Deviations a = (−15, −5, 5, 15), b = (−13.75, −7.75, 7.25, 14.25).
  const double ab = (-15 * -13.75) + (-5 * -7.75) + (5 * 7.25) + (15 * 14.25);
  const double aa = 225 + 25 + 25 + 225;
  const double bb = 13.75 * 13.75 + 7.75 * 7.75 + 7.25 * 7.25 + 14.25 * 14.25;
  EXPECT_NEAR(zncc(kA, kB), ab / std::sqrt(aa * bb), 1e-12);
  cv::Mat scaled;
  kA.convertTo(scaled, CV_32F, 3.0, -11.0);
  EXPECT_NEAR(zncc(kA, scaled), 1.0, 1e-12);  // gain and offset do not matter
  EXPECT_DOUBLE_EQ(zncc(kA, cv::Mat(2, 2, CV_8U, cv::Scalar(9))), 0.0);  // flat: no evidence
}

TEST(Similarity, ContractViolationsThrow) {
  EXPECT_THROW(sad(kA, cv::Mat(3, 2, CV_8U, cv::Scalar(0))), Error);
  EXPECT_THROW(nsad(kA, cv::Mat()), Error);
  EXPECT_THROW(ssd(kA, cv::Mat(2, 2, CV_8UC3, cv::Scalar(0))), Error);
}

// ---------------------------------------------------------------------------------------------------------------
// Ring layout.

TEST(RingLayout, ThirtyFiveHasTheEighteenRingsOfThePaper) {
  const RingLayout layout(35);
  EXPECT_EQ(layout.ring_count(), 18);
  EXPECT_EQ(layout.ring_pixel_count(0), 1);  // the centre pixel
  EXPECT_EQ(layout.ring_pixel_count(1), 8);
  EXPECT_EQ(layout.disc_pixel_count(), 973);
}

TEST(RingLayout, CountsForOtherSizes) {
  EXPECT_EQ(RingLayout(7).ring_count(), 4);
  EXPECT_EQ(RingLayout(8).ring_count(), 4);
  EXPECT_EQ(RingLayout(36).ring_count(), 18);
  EXPECT_EQ(RingLayout(60).ring_count(), 30);
  const RingLayout seven(7);
  EXPECT_EQ(seven.ring_pixel_count(0), 1);
  EXPECT_EQ(seven.ring_pixel_count(1), 8);
  EXPECT_EQ(seven.ring_pixel_count(2), 12);
  EXPECT_EQ(seven.ring_pixel_count(3), 16);
  const RingLayout eight(8);
  EXPECT_EQ(eight.ring_pixel_count(0), 4);  // even N: the four centre pixels at d = √2/2 form the first ring
}

TEST(RingLayout, EveryPixelIsInExactlyOneRingOrOutsideTheInscribedCircle) {
  for (int n : {7, 8, 20, 35, 36, 61}) {
    const RingLayout layout(n);
    const double c = (n - 1) / 2.0;
    std::vector<int> seen(static_cast<std::size_t>(n * n), 0);
    int total = 0;
    for (int k = 0; k < layout.ring_count(); ++k) {
      ASSERT_GT(layout.ring_pixel_count(k), 0) << "N=" << n << " ring " << k;
      for (const cv::Point& p : layout.ring_pixels(k)) {
        ++seen[static_cast<std::size_t>(p.y * n + p.x)];
        EXPECT_EQ(layout.ring_of(p.x, p.y), k);
        // Ring k is the annulus of rounded radius k (+1 for even N, whose first radius is 1).
        const double d = std::hypot(p.x - c, p.y - c);
        EXPECT_EQ(static_cast<int>(std::floor(d + 0.5)) - (n % 2 == 0 ? 1 : 0), k);
        ++total;
      }
    }
    EXPECT_EQ(total, layout.disc_pixel_count());
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const bool inside = std::hypot(x - c, y - c) < n / 2.0;
        EXPECT_EQ(seen[static_cast<std::size_t>(y * n + x)], inside ? 1 : 0) << "N=" << n << " (" << x << "," << y << ")";
        if (!inside) {
          EXPECT_EQ(layout.ring_of(x, y), -1);
        }
      }
    }
    int row_pixels = 0;
    for (const DiscRow& r : layout.disc_rows()) row_pixels += r.last_col - r.first_col + 1;
    EXPECT_EQ(row_pixels, layout.disc_pixel_count());
  }
  EXPECT_THROW(RingLayout(6), Error);
}

// ---------------------------------------------------------------------------------------------------------------
// Gradient modulus and ring profiles.

TEST(Gradient, LevelsAreTheRoundedModulusOfEquationFour) {
  cv::RNG rng(3);
  cv::Mat img(40, 50, CV_8U);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  for (GradientOperator op : {GradientOperator::central_difference, GradientOperator::sobel}) {
    const cv::Mat g = gradient_magnitude(img, cv::Rect(0, 0, img.cols, img.rows), op);
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const auto at = [&](int dx, int dy) {
          return static_cast<double>(img.at<std::uint8_t>(std::clamp(y + dy, 0, img.rows - 1),
                                                          std::clamp(x + dx, 0, img.cols - 1)));
        };
        double gx = at(1, 0) - at(-1, 0), gy = at(0, 1) - at(0, -1);
        if (op == GradientOperator::sobel) {
          gx = ((at(1, -1) - at(-1, -1)) + 2 * (at(1, 0) - at(-1, 0)) + (at(1, 1) - at(-1, 1))) / 4;
          gy = ((at(-1, 1) - at(-1, -1)) + 2 * (at(0, 1) - at(0, -1)) + (at(1, 1) - at(1, -1))) / 4;
        }
        const double level = std::min(std::floor(std::hypot(gx, gy) / std::sqrt(2.0) + 0.5), 255.0);
        ASSERT_EQ(g.at<std::uint8_t>(y, x), level) << "(" << x << "," << y << ")";
      }
    }
  }
  // A unit step: |g| = 255 (central difference across the edge) → 255/√2 → 180.
  cv::Mat step(5, 6, CV_8U, cv::Scalar(0));
  step.colRange(3, 6).setTo(255);
  EXPECT_EQ(gradient_magnitude(step, cv::Rect(0, 0, 6, 5), GradientOperator::central_difference).at<std::uint8_t>(2, 2),
            180);
}

TEST(RingProfile, GreyProfileIgnoresGainAndOffsetAndGradientProfileIgnoresGain) {
  const cv::Mat src = clutter({60, 60}, 4);
  cv::Mat patch;
  src(cv::Rect(10, 12, 35, 35)).convertTo(patch, CV_32F);
  const RingLayout layout(35);
  const RingChannelProfile a = ring_channel_profile(layout, patch, RingNormalisation::standardised);
  const RingChannelProfile b =
      ring_channel_profile(layout, patch * 0.55 + 37.0, RingNormalisation::standardised);
  const RingChannelProfile c = ring_channel_profile(layout, patch, RingNormalisation::relative);
  const RingChannelProfile d = ring_channel_profile(layout, patch * 1.7, RingNormalisation::relative);
  for (int k = 0; k < layout.ring_count(); ++k) {
    EXPECT_NEAR(a.mean[static_cast<std::size_t>(k)], b.mean[static_cast<std::size_t>(k)], 1e-5);
    EXPECT_NEAR(a.dipole[static_cast<std::size_t>(k)], b.dipole[static_cast<std::size_t>(k)], 1e-5);
    EXPECT_NEAR(c.mean[static_cast<std::size_t>(k)], d.mean[static_cast<std::size_t>(k)], 1e-5);
    EXPECT_NEAR(c.dipole[static_cast<std::size_t>(k)], d.dipole[static_cast<std::size_t>(k)], 1e-5);
  }
}

TEST(RingProfile, QuarterTurnsPermuteRingPixelsSoTheCostIsZero) {
  // Odd N: a 90° rotation maps every ring onto itself pixel for pixel, and the Sobel modulus is symmetric under it.
  const cv::Mat src = clutter({80, 80}, 9);
  const RingLayout layout(35);
  const cv::Point tl(20, 21);
  const RingProfile original = ring_profile(layout, src, tl);
  const RingProfile original_central = ring_profile(layout, src, tl, GradientOperator::central_difference);
  const cv::Rect square(tl - cv::Point(1, 1), cv::Size(37, 37));
  for (const auto code : {cv::ROTATE_90_CLOCKWISE, cv::ROTATE_180, cv::ROTATE_90_COUNTERCLOCKWISE}) {
    cv::Mat turned;
    cv::rotate(src(square), turned, code);
    const RingProfile p = ring_profile(layout, turned, {1, 1});
    EXPECT_NEAR(ring_cost(layout, original, p, {}), 0.0, 1e-9);
    RingCriterionParams central;
    central.gradient = GradientOperator::central_difference;
    EXPECT_NEAR(ring_cost(layout, original_central, ring_profile(layout, turned, {1, 1}, central.gradient), central),
                0.0, 1e-9);
  }
  // A different place of the same image is far away.
  EXPECT_GT(ring_cost(layout, original, ring_profile(layout, src, {40, 5}), {}), 0.1);
}

TEST(RingProfile, PixelWiseRingNsadIsNotRotationInvariant) {
  // The paper's Eq. (6) form: zero for the same patch, but a quarter turn permutes ring pixels and it notices.
  const cv::Mat src = clutter({80, 80}, 9);
  const RingLayout layout(35);
  const cv::Mat patch = src(cv::Rect(20, 21, 35, 35));
  cv::Mat turned;
  cv::rotate(patch, turned, cv::ROTATE_90_CLOCKWISE);
  EXPECT_NEAR(ring_pixel_nsad(layout, patch, patch), 0.0, 1e-12);
  EXPECT_NEAR(ring_pixel_nsad(layout, patch, patch + cv::Scalar(12)), 0.0, 1e-9);  // ring means remove offsets
  EXPECT_GT(ring_pixel_nsad(layout, patch, turned), 50.0);
}

TEST(RingCriterionParams, DefaultsValidateAndBadWeightsAreNamed) {
  EXPECT_NO_THROW(RingCriterionParams{}.validate());
  RingCriterionParams p;
  p.grey_weight = -1.0;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grey_weight"), std::string::npos);
  }
  p = {};
  p.grey_weight = 0.0;
  p.gradient_weight = 0.0;
  EXPECT_THROW(p.validate(), Error);
}

// ---------------------------------------------------------------------------------------------------------------
// The fast matcher against brute force.

/// Every position's cost by `cost_at`, and its minimum.
struct BruteForce {
  double best = std::numeric_limits<double>::infinity();
  cv::Point at;
};

BruteForce brute_force(RingMatcher& m, const cv::Mat& image) {
  BruteForce r;
  const int n = m.layout().size();
  for (int y = 0; y + n <= image.rows; ++y) {
    for (int x = 0; x + n <= image.cols; ++x) {
      const double c = m.cost_at(image, {x, y});
      if (c < r.best) {
        r.best = c;
        r.at = {x, y};
      }
    }
  }
  return r;
}

TEST(RingMatcher, CostAtEqualsTheReferenceProfiles) {
  const cv::Mat image = clutter({120, 100}, 21);
  for (int n : {7, 12, 35}) {
    RingMatcher m(n);
    m.set_template(patch_with_margin(image, {30, 20}, n));
    for (const cv::Point p : {cv::Point(0, 0), cv::Point(31, 22), cv::Point(120 - n, 100 - n), cv::Point(50, 7)}) {
      const double reference = ring_cost(m.layout(), m.template_profile(), ring_profile(m.layout(), image, p), {});
      EXPECT_NEAR(m.cost_at(image, p), reference, 2e-5 * (1.0 + reference)) << "N=" << n << " at " << p;
    }
    EXPECT_NEAR(m.cost_at(image, {30, 20}), 0.0, 1e-5);
  }
}

TEST(RingMatcher, ThePapersCriterionEqualsItsReference) {
  // The criterion of `dtm.preset=paper`: ring means only, Eq. (4) by central differences, every disc pixel counted
  // once (w_i = N_i / Σ N_k). The matcher's cost is the reference criterion's with the same options, and each
  // option changes the cost (it reaches the matcher).
  const cv::Mat image = clutter({120, 100}, 21);
  RingCriterionParams paper;
  paper.ring_dipole = false;
  paper.gradient = GradientOperator::central_difference;
  paper.ring_weights = RingWeighting::pixels;
  const RingLayout layout(35);
  const std::vector<double> w = ring_weights(layout, RingWeighting::pixels);
  double total = 0.0;
  for (int k = 0; k < layout.ring_count(); ++k) {
    EXPECT_NEAR(w[static_cast<std::size_t>(k)],
                static_cast<double>(layout.ring_pixel_count(k)) / layout.disc_pixel_count(), 1e-12);
    total += w[static_cast<std::size_t>(k)];
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_EQ(ring_weights(layout), ring_weights(layout, RingWeighting::sqrt_pixels));
  for (int n : {15, 35}) {
    RingMatcher m(n, paper);
    m.set_template(patch_with_margin(image, {30, 20}, n));
    RingCriterionParams sqrt_weights = paper;
    sqrt_weights.ring_weights = RingWeighting::sqrt_pixels;
    RingMatcher other(n, sqrt_weights);
    other.set_template(patch_with_margin(image, {30, 20}, n));
    for (const cv::Point p : {cv::Point(0, 0), cv::Point(31, 22), cv::Point(120 - n, 100 - n), cv::Point(50, 7)}) {
      const RingProfile candidate = ring_profile(m.layout(), image, p, GradientOperator::central_difference);
      const double reference = ring_cost(m.layout(), m.template_profile(), candidate, paper);
      EXPECT_NEAR(m.cost_at(image, p), reference, 2e-5 * (1.0 + reference)) << "N=" << n << " at " << p;
      EXPECT_GT(std::abs(m.cost_at(image, p) - other.cost_at(image, p)), 1e-4) << "N=" << n << " at " << p;
    }
    EXPECT_NEAR(m.cost_at(image, {30, 20}), 0.0, 1e-5);
    // The exhaustive search finds the brute-force minimum of this criterion too.
    const BruteForce expected = brute_force(m, image);
    SearchOptions exhaustive;
    exhaustive.subpixel = false;
    const MatchResult r = m.search(image, cv::Rect(0, 0, image.cols, image.rows), exhaustive);
    EXPECT_EQ(r.top_left, expected.at) << "N=" << n;
    EXPECT_NEAR(r.cost, expected.best, 1e-6) << "N=" << n;
  }
}

TEST(RingMatcher, ExhaustiveSearchEqualsBruteForce) {
  // A noisy, rotated copy so that the minimum is not zero and many positions compete.
  const cv::Mat base = clutter({110, 96}, 5);
  const cv::Mat image = with_noise(rotated(base, {55, 48}, 20.0), 4.0, 1);
  for (int n : {9, 23, 36}) {
    RingMatcher m(n);
    m.set_template(patch_with_margin(base, {40, 30}, n));
    const BruteForce expected = brute_force(m, image);
    SearchOptions exhaustive;
    exhaustive.subpixel = false;
    const MatchResult r = m.search(image, cv::Rect(0, 0, image.cols, image.rows), exhaustive);
    ASSERT_TRUE(r.found);
    EXPECT_NEAR(r.cost, expected.best, 1e-6) << "N=" << n;
    EXPECT_EQ(r.top_left, expected.at) << "N=" << n;
    EXPECT_EQ(r.positions, (image.cols - n + 1) * (image.rows - n + 1));
    if (n >= 20) {
      EXPECT_LT(r.evaluated, r.positions / 4) << "N=" << n;  // the lower bound spared most full evaluations
    }
    RecordProperty("evaluated_N" + std::to_string(n), std::to_string(r.evaluated) + "/" + std::to_string(r.positions));
    // The same minimum with a hint, from any starting row.
    const MatchResult hinted = m.search(image, cv::Rect(0, 0, image.cols, image.rows), exhaustive, cv::Point(3, 60));
    EXPECT_EQ(hinted.top_left, expected.at);
  }
}

TEST(RingMatcher, PixelWiseCriterionSearchEqualsBruteForce) {
  const cv::Mat image = with_noise(clutter({70, 64}, 8), 3.0, 2);
  RingCriterionParams p;
  p.criterion = RingCriterion::ring_pixel_nsad;
  RingMatcher m(15, p);
  m.set_template(patch_with_margin(image, {20, 30}, 15));
  const BruteForce expected = brute_force(m, image);
  SearchOptions o;
  o.subpixel = false;
  const MatchResult r = m.search(image, cv::Rect(0, 0, image.cols, image.rows), o);
  EXPECT_EQ(r.top_left, expected.at);
  EXPECT_NEAR(r.cost, expected.best, 1e-6);
  EXPECT_EQ(r.top_left, cv::Point(20, 30));
  // Its cost is the mean of W1·(Eq. (6) on grey) + W2·(Eq. (6) on the gradient) over the disc pixels.
  const cv::Point q(33, 11);
  const cv::Rect sq(q, cv::Size(15, 15));
  const cv::Rect t(20, 30, 15, 15);
  const double grey = ring_pixel_nsad(m.layout(), image(t), image(sq));
  const double grad = ring_pixel_nsad(m.layout(), gradient_magnitude(image, t), gradient_magnitude(image, sq));
  EXPECT_NEAR(m.cost_at(image, q), (0.7 * grey + 0.3 * grad) / m.layout().disc_pixel_count(), 1e-4);
}

TEST(RingMatcher, RingsMeansOnlyOptionIsALowerBoundOfTheFullCriterion) {
  const cv::Mat image = clutter({90, 90}, 12);
  RingCriterionParams means_only;
  means_only.ring_dipole = false;
  RingMatcher full(25), partial(25, means_only);
  full.set_template(patch_with_margin(image, {10, 40}, 25));
  partial.set_template(patch_with_margin(image, {10, 40}, 25));
  for (const cv::Point p : {cv::Point(3, 3), cv::Point(50, 12), cv::Point(60, 60)}) {
    EXPECT_LT(partial.cost_at(image, p), full.cost_at(image, p));
    EXPECT_GT(partial.cost_at(image, p), 0.0);
  }
}

TEST(RingMatcher, SubpixelRefinementRecoversAHalfPixelShift) {
  // The scene is the template's source shifted by (0.5, 0) px (bilinear): the refined centre moves by ~0.5 px.
  const cv::Mat base = clutter({120, 120}, 30);
  cv::Mat blurred;
  cv::GaussianBlur(base, blurred, {0, 0}, 1.2);  // smooth enough for a parabola to describe the cost
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 0.5, 0, 1, 0);
  cv::warpAffine(blurred, shifted, shift, blurred.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  RingMatcher m(31);
  m.set_template(patch_with_margin(blurred, {40, 45}, 31));
  const MatchResult r = m.search(shifted, cv::Rect(20, 25, 40, 40));
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.centre.x, 40 + 31 / 2.0 + 0.5, 0.25);
  EXPECT_NEAR(r.centre.y, 45 + 31 / 2.0, 0.25);
}

TEST(RingMatcher, CoarseToFineFindsAMatchExhaustiveFinds) {
  // A smooth scene (wide cost basins): the paper's coarse grid plus fine squares lands on the exhaustive minimum
  // after visiting a fraction of the positions.
  cv::Mat base = clutter({320, 240}, 44);
  cv::GaussianBlur(base, base, {0, 0}, 2.5);
  const cv::Mat scene = with_noise(rotated(base, {200, 150}, 35.0), 2.0, 3);
  RingMatcher m(35);
  m.set_template(patch_with_margin(base, {200 - 17, 150 - 17}, 35));
  SearchOptions ctf;
  ctf.strategy = SearchStrategy::coarse_to_fine;
  const MatchResult coarse = m.search(scene, cv::Rect(0, 0, scene.cols, scene.rows), ctf);
  const MatchResult full = m.search(scene, cv::Rect(0, 0, scene.cols, scene.rows));
  ASSERT_TRUE(coarse.found);
  EXPECT_EQ(coarse.top_left, full.top_left);
  EXPECT_NEAR(coarse.centre.x, 200.5, 1.5);
  EXPECT_NEAR(coarse.centre.y, 150.5, 1.5);
  EXPECT_LT(coarse.positions, full.positions / 8);
  EXPECT_EQ(automatic_coarse_step(35), 4);
  EXPECT_EQ(automatic_coarse_step(60), 8);
  EXPECT_EQ(automatic_coarse_step(7), 2);
  // Section 2.2 as printed: one coarse minimum, refined over the square of side N centred on it (±⌊N/2⌋ for the
  // step N; here the automatic 4 and 5). At the automatic step the same minimum on this smooth scene; at either
  // the fine search visits (2⌊N/2⌋ + 1)² positions instead of (2N + 1)² (far from the border: none is clipped).
  for (const int step : {4, 5}) {
    SearchOptions paper = ctf;
    paper.coarse_step = step;
    paper.coarse_candidates = 1;
    SearchOptions wide = paper;
    paper.fine_square = FineSquare::one_step;
    const MatchResult narrow = m.search(scene, cv::Rect(0, 0, scene.cols, scene.rows), paper);
    const MatchResult broad = m.search(scene, cv::Rect(0, 0, scene.cols, scene.rows), wide);
    ASSERT_TRUE(narrow.found);
    if (step == automatic_coarse_step(35)) {
      EXPECT_EQ(narrow.top_left, full.top_left);
      EXPECT_EQ(broad.top_left, full.top_left);
    }
    const int half = 2 * (step / 2) + 1;
    EXPECT_EQ(broad.positions - narrow.positions, (2 * step + 1) * (2 * step + 1) - half * half) << "step " << step;
  }
}

/// A 21×21 template from clutter, pasted twice into other clutter: as it is at (30, 50), and turned by 60° with
/// noise at (190, 120).
struct TwoCopies {
  static constexpr int kSide = 21;
  cv::Mat scene = clutter({260, 200}, 8);
  cv::Mat templ;
  TwoCopies() {
    const cv::Mat source = clutter({120, 120}, 7);
    source(cv::Rect(40, 40, kSide, kSide)).copyTo(scene(cv::Rect(30, 50, kSide, kSide)));
    const cv::Mat turned = with_noise(rotated(source, {50.0f, 50.0f}, 60.0), 3.0, 9);
    turned(cv::Rect(40, 40, kSide, kSide)).copyTo(scene(cv::Rect(190, 120, kSide, kSide)));
    templ = patch_with_margin(source, {40, 40}, kSide);
  }
};

TEST(RingMatcher, SearchMinimaAreDistinctCheapestFirstAndTheFirstIsTheSearch) {
  // The template pasted twice into clutter, once as it is and once turned and noisy: the two lowest distinct minima
  // of the exhaustive search are the two copies, the exact one first; the third is a look-alike elsewhere. Each is
  // at least N/2 + 1 away from the others along some axis, with either strategy.
  constexpr int n = TwoCopies::kSide;
  const TwoCopies copies;
  const cv::Mat& scene = copies.scene;
  RingMatcher m(n);
  m.set_template(copies.templ);
  const cv::Rect all(0, 0, scene.cols, scene.rows);
  for (const SearchStrategy strategy : {SearchStrategy::exhaustive, SearchStrategy::coarse_to_fine}) {
    SearchOptions options;
    options.strategy = strategy;
    options.matches = 3;
    const std::vector<MatchResult> minima = m.search_minima(scene, all, options);
    ASSERT_EQ(minima.size(), 3u);
    if (strategy == SearchStrategy::exhaustive) {  // (a coarse grid may step over a copy's narrow basin)
      EXPECT_EQ(minima[0].top_left, cv::Point(30, 50));
      EXPECT_NEAR(minima[1].top_left.x, 190, 1);
      EXPECT_NEAR(minima[1].top_left.y, 120, 1);
    }
    for (std::size_t i = 0; i < minima.size(); ++i) {
      EXPECT_TRUE(minima[i].found);
      if (i > 0) {
        EXPECT_LE(minima[i - 1].cost, minima[i].cost);
      }
      for (std::size_t j = 0; j < i; ++j) {
        EXPECT_GT(std::max(std::abs(minima[i].top_left.x - minima[j].top_left.x),
                           std::abs(minima[i].top_left.y - minima[j].top_left.y)),
                  n / 2);
      }
    }
    const MatchResult one = m.search(scene, all, options);
    EXPECT_EQ(one.top_left, minima[0].top_left);
    EXPECT_DOUBLE_EQ(one.cost, minima[0].cost);
  }
  SearchOptions none;
  none.matches = 0;
  EXPECT_THROW(m.search_minima(scene, all, none), Error);
}

TEST(RingMatcher, SearchContract) {
  RingMatcher m(11);
  const cv::Mat image = clutter({40, 40}, 1);
  EXPECT_THROW(m.search(image, cv::Rect(0, 0, 40, 40)), Error);  // no template yet
  EXPECT_THROW(m.set_template(image(cv::Rect(0, 0, 11, 11))), Error);  // the margin is missing
  m.set_template(patch_with_margin(image, {5, 5}, 11));
  EXPECT_FALSE(m.search(image, cv::Rect(35, 35, 5, 5)).found);  // no position fits
  EXPECT_THROW(m.cost_at(image, {30, 30}), Error);
  SearchOptions bad;
  bad.coarse_candidates = 0;
  EXPECT_THROW(m.search(image, cv::Rect(0, 0, 40, 40), bad), Error);
  EXPECT_THROW(patch_with_margin(image, {35, 0}, 11), Error);
}

// ---------------------------------------------------------------------------------------------------------------
// THE rotation test: a template cut from a textured image, rotated by every angle from 0° to 345° in 15° steps
// about its centre and placed into a cluttered image, is found within 1.5 px by the ring criterion; standard
// template matching (cv::matchTemplate, TM_CCOEFF_NORMED, the `tm` baseline) is not, at large angles.

struct Placement {
  cv::Mat scene;
  cv::Point2d centre;  // true centre of the placed square, continuous coordinates
};

constexpr int kTemplate = 35;
const cv::Point2f kSourceCentre(150.0f, 140.0f);

/// The template source: clutter of its own seed; the template is the 35×35 square centred on kSourceCentre.
const cv::Mat& source() {
  static const cv::Mat s = clutter({300, 280}, 101);
  return s;
}

cv::Point template_top_left() {
  return {static_cast<int>(kSourceCentre.x) - kTemplate / 2, static_cast<int>(kSourceCentre.y) - kTemplate / 2};
}

/// The source rotated by `degrees` about the template centre, its central square pasted at `at` into clutter of
/// seed `seed`; `gain`/`offset` applied to the pasted square, `noise` to the whole scene.
Placement place(double degrees, int seed, double gain = 1.0, double offset = 0.0, double noise = 0.0) {
  const cv::Mat turned = rotated(source(), kSourceCentre, degrees);
  cv::Mat scene = clutter({240, 220}, seed);
  const cv::Point at(90 + seed % 37, 70 + seed % 41);
  const cv::Rect from(template_top_left(), cv::Size(kTemplate, kTemplate));
  cv::Mat square;
  turned(from).convertTo(square, CV_8U, gain, offset);
  square.copyTo(scene(cv::Rect(at, from.size())));
  if (noise > 0.0) scene = with_noise(scene, noise, seed);
  return {scene, {at.x + kTemplate / 2.0, at.y + kTemplate / 2.0}};
}

/// Centre error of the ring matcher over the whole scene, and of cv::matchTemplate.
struct Errors {
  double ring = 0.0;
  double tm = 0.0;
};

Errors locate(RingMatcher& m, const Placement& p) {
  const MatchResult r = m.search(p.scene, cv::Rect(0, 0, p.scene.cols, p.scene.rows));
  cv::Mat response;
  cv::matchTemplate(p.scene, source()(cv::Rect(template_top_left(), cv::Size(kTemplate, kTemplate))), response,
                    cv::TM_CCOEFF_NORMED);
  cv::Point best;
  cv::minMaxLoc(response, nullptr, nullptr, nullptr, &best);
  return {std::hypot(r.centre.x - p.centre.x, r.centre.y - p.centre.y),
          std::hypot(best.x + kTemplate / 2.0 - p.centre.x, best.y + kTemplate / 2.0 - p.centre.y)};
}

RingMatcher source_matcher() {
  RingMatcher m(kTemplate);
  m.set_template(patch_with_margin(source(), template_top_left(), kTemplate));
  return m;
}

TEST(RotationInvariance, RingCriterionFindsEveryRotationWhereTemplateMatchingFails) {
  RingMatcher m = source_matcher();
  int tm_failures = 0;
  double worst = 0.0;
  for (int degrees = 0; degrees < 360; degrees += 15) {
    const Errors e = locate(m, place(degrees, 200 + degrees));
    EXPECT_LE(e.ring, 1.5) << degrees << "°";
    worst = std::max(worst, e.ring);
    if (e.tm > 5.0) ++tm_failures;
    if (degrees == 0) {
      EXPECT_LE(e.tm, 0.5);  // unrotated, template matching works too
    }
    if (degrees >= 90 && degrees <= 270) {
      EXPECT_GT(e.tm, 5.0) << "tm at " << degrees << "°";
    }
  }
  EXPECT_GE(tm_failures, 16) << "template matching should fail at most angles";
  RecordProperty("worst_ring_error_px", std::to_string(worst));
}

TEST(RotationInvariance, SearchReadsTheAngleTheTemplateIsTurnedBy) {
  // The rings' first harmonics turn with the template: the search reads the angle at its best position (what dtm
  // turns a match back by), the same number rotation_at gives there.
  RingMatcher m = source_matcher();
  SearchOptions options;
  options.rotation = true;
  double worst = 0.0;
  for (int degrees = 0; degrees < 360; degrees += 15) {
    const Placement p = place(degrees, 600 + degrees);
    const MatchResult r = m.search(p.scene, cv::Rect(0, 0, p.scene.cols, p.scene.rows), options);
    ASSERT_TRUE(r.found);
    ASSERT_TRUE(std::isfinite(r.rotation)) << degrees << "°";
    const double error = std::abs(std::remainder(r.rotation - degrees, 360.0));
    EXPECT_LE(error, 4.0) << degrees << "°: read " << r.rotation << "°";
    worst = std::max(worst, error);
    EXPECT_DOUBLE_EQ(r.rotation, m.rotation_at(p.scene, r.top_left)) << degrees << "°";
  }
  EXPECT_TRUE(std::isnan(m.search(place(0, 600).scene, cv::Rect(0, 0, 10, 10)).rotation)) << "not asked for";
  RecordProperty("worst_angle_error_deg", std::to_string(worst));
}

TEST(RotationInvariance, RotationOfAFlatSquareIsNaN) {
  RingMatcher m = source_matcher();
  const cv::Mat flat(60, 60, CV_8U, cv::Scalar(128));
  EXPECT_TRUE(std::isnan(m.rotation_at(flat, {5, 5})));
  EXPECT_THROW(m.rotation_at(flat, {30, 30}), Error);  // the square does not fit
}

TEST(RotationInvariance, HoldsUnderGainAndOffsetChanges) {
  RingMatcher m = source_matcher();
  for (int degrees = 0; degrees < 360; degrees += 15) {
    EXPECT_LE(locate(m, place(degrees, 300 + degrees, 0.6, 45.0)).ring, 1.5) << "darker, lifted, " << degrees << "°";
    EXPECT_LE(locate(m, place(degrees, 400 + degrees, 1.25, -25.0)).ring, 1.5) << "brighter, " << degrees << "°";
  }
}

TEST(RotationInvariance, HoldsUnderGaussianNoise) {
  RingMatcher m = source_matcher();
  for (int degrees = 0; degrees < 360; degrees += 15) {
    EXPECT_LE(locate(m, place(degrees, 500 + degrees, 1.0, 0.0, 6.0)).ring, 1.5) << "σ = 6, " << degrees << "°";
  }
}

}  // namespace
}  // namespace tmtrack
