#pragma once
// Internal: the turned template's proposal of `dtm` (`turned_proposal`, src/track/dtm.cpp; docs/dtm.md "The decision
// layer"): the best ZNCC match in the window of the template turned by the angle the target is expected at, and
// that angle (`predict_turn`).

#include <cstddef>
#include <deque>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "match/prepared_ncc.hpp"
#include "tmtrack/match/ring_matcher.hpp"

namespace tmtrack::dtm_proposal {

/// The turn per frame is fitted over this many consecutive tracking frames, and used when its slope exceeds this
/// many standard errors (Student's t with 3 degrees of freedom: 3.18 at 95 %).
inline constexpr std::size_t kTurnFramePoints = 5;
inline constexpr double kTurnSignificance = 3.18;

/// The angle the target is expected at: the last tracking frame's, plus (with `predict`) the significant turn per
/// frame of the last kTurnFramePoints consecutive tracking frames.
class TurnPredictor {
 public:
  explicit TurnPredictor(bool predict = true) : predict_(predict) {}
  /// A tracking frame's angle (degrees): kept unwrapped, each the nearest turn of the one before.
  void remember(double angle);
  /// A frame not tracking: the next tracking frame starts the history again (the last angle is kept).
  void forget();
  /// A new track: no history, angle 0.
  void reset() {
    forget();
    last_ = 0.0;
  }
  [[nodiscard]] double predicted() const { return last_ + velocity_; }

  /// The least-squares slope of `angles` (consecutive frames) when it is more than kTurnSignificance standard
  /// errors (the residuals' spread), else 0: a target that does not turn shows angles scattered by the
  /// verification's noise, and turning its proposal by that scatter's slope would only add to it.
  [[nodiscard]] static double significant_turn(const std::deque<double>& angles);

 private:
  bool predict_;
  std::deque<double> angles_;  // the last kTurnFramePoints tracking frames' angles, unwrapped
  double velocity_ = 0.0;      // their significant turn per frame, else 0
  double last_ = 0.0;          // the angle the last tracking frame's match was turned back by
};

/// The best ZNCC (TM_CCOEFF_NORMED) match of a template turned by an angle, over a window. Keeps its buffers
/// between frames.
class TurnedProposal {
 public:
  /// The best match over `positions` (top-left corners in `grey`) of the N×N square of `template_patch` ((N+2)²
  /// CV_32F, N = `size`) turned by `angle` degrees, at its sub-pixel peak, `rotation` = `angle`; none when the
  /// window is smaller than the template. Its ring cost is not measured (NaN). With `coarse_to_fine` the template
  /// and the window are reduced by 2 first, and the best full-resolution peak within 2 px of the 2 best coarse
  /// peaks is the match. `visited` grows by the positions correlated.
  std::optional<MatchResult> find(const cv::Mat& grey, const cv::Rect& positions, const cv::Mat& template_patch,
                                  int size, double angle, bool coarse_to_fine, int& visited);

 private:
  /// turned_ = the N×N square turned about its centre by `angle` degrees (the inverse of the verification's turn
  /// of the match), 8-bit like the grey image so the ZNCC compares like with like: bilinear samples of the (N+2)²
  /// template, its margin included, the edge repeated beyond it. Made every frame: the template is blended, and
  /// the angle changes, on nearly every tracking frame.
  void turn_template(const cv::Mat& template_patch, int size, double angle);

  cv::Mat turned_;
  PreparedTemplate prepared_turned_, prepared_coarse_;
  std::vector<int> turn_index_;  // turn_template's per-row taps
  std::vector<float> turn_wx_, turn_wy_;
};

}  // namespace tmtrack::dtm_proposal
