// dtm's target model on real sequences of ../shared/datasets (skipped when absent): each of its switches changes
// what the run shows, in the direction docs/dtm.md "A status a robot can trust" measures over the 19 sequences.
// The figures asserted are far from the measured ones (the margins are wide), and none depends on time.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/track/dtm.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

const fs::path kDatasets = TMTRACK_DATASETS_DIR;

struct DtmRun {
  int claimed = 0;
  int false_claims = 0;  // claimed with IoU < 0.1
  double mean_iou = 0.0;
  int reacquired = 0;
};

DtmRun run_dtm(const std::string& sequence, const DtmParams& params) {
  Sequence seq = open_sequence((kDatasets / sequence).string());
  std::unique_ptr<Tracker> tracker = create_dtm_tracker(params);
  DtmRun run;
  int frames = 0;
  for (std::size_t i = 0;; ++i) {
    std::optional<Frame> f = seq.frames->next();
    if (!f) break;
    if (i == 0) {
      tracker->init(f->image, *seq.groundtruth[0]);
      continue;
    }
    const TrackResult r = tracker->update(f->image);
    const double overlap = r.box && seq.groundtruth[i] ? iou(*r.box, *seq.groundtruth[i]) : 0.0;
    run.mean_iou += overlap;
    ++frames;
    if (r.status == Status::tracking || r.status == Status::reacquired) {
      ++run.claimed;
      if (overlap < 0.1) ++run.false_claims;
    }
    if (r.status == Status::reacquired) ++run.reacquired;
    EXPECT_GE(r.score, 0.0);
    EXPECT_LE(r.score, 1.0);
  }
  run.mean_iou /= std::max(1, frames);
  return run;
}

bool present(const std::string& sequence) { return fs::exists(kDatasets / sequence / "groundtruth_rect.txt"); }

// OTB_Skiing: the decision layer drifts off the skier early and keeps saying `tracking` (most of its claimed frames
// off the target); the target model does not vouch for most of those boxes.
TEST(DtmTargetModel, DoesNotClaimABoxTheDecisionLayerDriftedOffTheTarget) {
  if (!present("OTB_Skiing")) GTEST_SKIP() << "dataset not present: " << kDatasets / "OTB_Skiing";
  DtmParams without;
  without.target_model = false;
  const DtmRun off = run_dtm("OTB_Skiing", without);
  DtmParams with;
  with.redetect = false;  // the claim alone: the same boxes
  const DtmRun on = run_dtm("OTB_Skiing", with);
  ASSERT_GT(off.claimed, 40);
  EXPECT_GT(off.false_claims, off.claimed / 2) << "the decision layer alone claims the drifted boxes";
  // Measured: 9 of 17 claims off the target with it (against about 70 of 80 without); the skier's drifted box is
  // still vouched for on a few frames, so the assertion is on the count of false claims.
  EXPECT_LT(on.false_claims * 4, off.false_claims) << "the target model withholds most of the false claims";
  EXPECT_NEAR(on.mean_iou, off.mean_iou, 1e-12) << "the claim does not move the boxes";
}

// OTB_Bird2: the decision layer loses the bird behind the occluder and never finds it; the target model's
// whole-frame detection at several sizes does (measured mean IoU about 0.07 without, 0.6 with).
TEST(DtmTargetModel, RedetectionFindsTheTargetTheDecisionLayerLost) {
  if (!present("OTB_Bird2")) GTEST_SKIP() << "dataset not present: " << kDatasets / "OTB_Bird2";
  DtmParams without;
  without.redetect = false;
  const DtmRun off = run_dtm("OTB_Bird2", without);
  const DtmRun on = run_dtm("OTB_Bird2", DtmParams{});
  EXPECT_LT(off.mean_iou, 0.25);
  EXPECT_GT(on.mean_iou, 0.45);
  EXPECT_GT(on.reacquired, 0);
}

}  // namespace
}  // namespace tmtrack::test
