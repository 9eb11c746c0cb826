#include "tmtrack/eval/scene_trial.hpp"

#include <cmath>
#include <limits>

#include <sstream>
#include <string>

namespace tmtrack {
namespace {

/// The arguments streamed one after another, doubles with `digits` decimals.
template <class... Args>
std::string text(int digits, const Args&... args) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  (out << ... << args);
  return out.str();
}

}  // namespace

SceneTrialResult run_scene_trial(const Scene& scene, Tracker& tracker, const SceneCriteria& c) {
  const int frames = scene.options().frames;
  SceneTrialResult out;
  tracker.init(scene.render(1), scene.truth(1).box);
  int last_hidden = -1, with_box = 0;
  double error_sum = 0.0;
  for (int f = 2; f <= frames; ++f) {
    const FrameTruth truth = scene.truth(f);
    const TrackResult r = tracker.update(scene.render(f));
    const double error = r.box ? distance(r.box->centre(), truth.centre()) : std::numeric_limits<double>::infinity();
    if (truth.visible_fraction == 0.0) {
      ++out.hidden;
      last_hidden = f;
      out.visible_again.reset();
      out.tracking_again.reset();
      if (r.status == Status::lost || r.status == Status::coasting) ++out.hidden_flagged;
      continue;
    }
    if (truth.visible_fraction < 1.0) continue;
    ++out.visible;
    const bool precise = error <= c.radius_px;
    if (precise) ++out.precise;
    if (r.box) {
      ++with_box;
      error_sum += error;
    }
    if (last_hidden > 0 && !out.visible_again) out.visible_again = f;
    if (last_hidden > 0 && !out.tracking_again && precise &&
        (r.status == Status::tracking || r.status == Status::reacquired)) {
      out.tracking_again = f;
    }
  }
  out.mean_error = with_box > 0 ? error_sum / with_box : std::numeric_limits<double>::quiet_NaN();

  if (out.visible == 0) out.failures.push_back("the target is never fully visible after frame 1");
  if (out.visible > 0 && out.precision() < c.min_precision) {
    out.failures.push_back(text(3, "precision ", out.precision(), " < ", c.min_precision, " (", out.precise, " of ",
                                out.visible, " fully visible frames precise)"));
  }
  if (with_box > 0 && !(out.mean_error < c.max_mean_error)) {
    out.failures.push_back(text(2, "mean error ", out.mean_error, " px >= ", c.max_mean_error, " px"));
  }
  if (out.hidden_flagged < out.hidden) {
    out.failures.push_back(
        text(0, out.hidden - out.hidden_flagged, " of ", out.hidden, " hidden frames not lost or coasting"));
  }
  if (out.hidden > 0) {
    if (!out.visible_again) {
      out.failures.push_back("the target is never fully visible after it was hidden");
    } else if (!out.tracking_again) {
      out.failures.push_back(text(0, "never tracking again after the occlusion (visible again at frame ",
                                  *out.visible_again, ")"));
    } else if (*out.tracking_again > *out.visible_again + c.reacquire_frames) {
      out.failures.push_back(text(0, "tracking again at frame ", *out.tracking_again, ", ",
                                  *out.tracking_again - *out.visible_again, " frames after it is visible again (> ",
                                  c.reacquire_frames, ")"));
    }
  }
  return out;
}

}  // namespace tmtrack
