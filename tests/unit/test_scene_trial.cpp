// run_scene_trial judges a run by the scene's truth: oracle trackers that know the truth and differ only in what
// they report while the target is hidden, or in how late they have it again, pass or fail as the criteria say.
#include <gtest/gtest.h>

#include <string>

#include "tmtrack/eval/scene_trial.hpp"

namespace tmtrack {
namespace {

/// Reports the true box, shifted by `offset` px, with status `tracking`; while the target is hidden (and for
/// `late` frames after it is fully visible again) it reports `hidden_status` with no box.
class Oracle final : public Tracker {
 public:
  Oracle(const Scene& scene, Status hidden_status, int late = 0, double offset = 0.0)
      : scene_(scene), hidden_status_(hidden_status), late_(late), offset_(offset) {}
  std::string_view name() const override { return "oracle"; }
  std::vector<ParamEntry> params() const override { return {}; }

 protected:
  void do_init(const cv::Mat&, const Box&) override { frame_ = 1; }
  TrackResult do_update(const cv::Mat&) override {
    const FrameTruth t = scene_.truth(++frame_);
    TrackResult r;
    if (t.visible_fraction == 0.0) {
      since_hidden_ = 0;
      r.status = hidden_status_;
      return r;
    }
    if (since_hidden_ >= 0 && t.visible_fraction == 1.0 && since_hidden_++ < late_) {
      r.status = Status::lost;
      return r;
    }
    r.box = Box{t.box.x + offset_, t.box.y, t.box.width, t.box.height};
    r.status = Status::tracking;
    return r;
  }

 private:
  const Scene& scene_;
  Status hidden_status_;
  int late_;
  double offset_;
  int frame_ = 0;
  int since_hidden_ = -1;  // fully visible frames since the last hidden one (−1: never hidden yet)
};

std::unique_ptr<Scene> small_occlusion() {
  SceneOptions options;
  options.frames = 180;
  options.size = {192, 144};
  return make_scene(SceneKind::occlusion, options);
}

TEST(SceneTrial, AnOracleThatSaysLostWhileHiddenPasses) {
  const auto scene = small_occlusion();
  Oracle oracle(*scene, Status::lost);
  const SceneTrialResult r = run_scene_trial(*scene, oracle);
  EXPECT_TRUE(r.passed()) << (r.failures.empty() ? "" : r.failures.front());
  EXPECT_EQ(r.precision(), 1.0);
  EXPECT_EQ(r.mean_error, 0.0);
  EXPECT_GE(r.hidden, 25);
  EXPECT_EQ(r.hidden_flagged, r.hidden);
  ASSERT_TRUE(r.visible_again && r.tracking_again);
  EXPECT_EQ(*r.tracking_again, *r.visible_again);
}

TEST(SceneTrial, ClaimingToTrackAHiddenTargetFails) {
  const auto scene = small_occlusion();
  Oracle oracle(*scene, Status::tracking);
  const SceneTrialResult r = run_scene_trial(*scene, oracle);
  EXPECT_FALSE(r.passed());
  EXPECT_EQ(r.hidden_flagged, 0);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_NE(r.failures.front().find("hidden frames not lost or coasting"), std::string::npos) << r.failures.front();
}

TEST(SceneTrial, ReacquiringThreeFramesLatePassesFourFails) {
  const auto scene = small_occlusion();
  Oracle three(*scene, Status::coasting, 3);
  const SceneTrialResult ok = run_scene_trial(*scene, three);
  EXPECT_TRUE(ok.passed()) << (ok.failures.empty() ? "" : ok.failures.front());
  ASSERT_TRUE(ok.visible_again && ok.tracking_again);
  EXPECT_EQ(*ok.tracking_again, *ok.visible_again + 3);

  Oracle four(*scene, Status::coasting, 4);
  const SceneTrialResult late = run_scene_trial(*scene, four);
  EXPECT_FALSE(late.passed());
  ASSERT_FALSE(late.failures.empty());
  EXPECT_NE(late.failures.back().find("4 frames after it is visible again"), std::string::npos)
      << late.failures.back();
}

TEST(SceneTrial, AnOffsetBeyondTheRadiusIsImpreciseAndOneWithinItIsNot) {
  const auto scene = small_occlusion();
  Oracle near(*scene, Status::lost, 0, 2.0);
  const SceneTrialResult a = run_scene_trial(*scene, near);
  EXPECT_TRUE(a.passed());
  EXPECT_NEAR(a.mean_error, 2.0, 1e-9);

  Oracle far(*scene, Status::lost, 0, 25.0);
  const SceneTrialResult b = run_scene_trial(*scene, far);
  EXPECT_FALSE(b.passed());
  EXPECT_EQ(b.precise, 0);
  EXPECT_FALSE(b.tracking_again.has_value());
}

}  // namespace
}  // namespace tmtrack
