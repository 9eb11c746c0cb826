// dtm on the `satellite` and `occlusion` scenes (issue 3, "what it must show"): it keeps the target
// (precision@20 ≥ 0.95 over the frames where the target is fully visible), reports `lost` or `coasting` while the
// target is completely hidden, and is tracking it again at most 3 frames after it is fully visible again — on seeds
// and frame sizes other than the ones it was developed on (1–13 at 480×360, 640×480, 800×600, 1024×768, 1280×960).
// The session-9 decision layer was developed on these 12 cases (and the 19 real sequences); its held-out scene
// runs (occlusion 701–730, satellite 701–710, the conditions on 711–720) are in docs/dtm-log.md; today's fresh
// ranges in docs/dtm.md, "What it shows".
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "tmtrack/eval/scene_trial.hpp"
#include "tmtrack/sim/scenes.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

struct SceneCase {
  SceneKind kind;
  std::uint64_t seed;
  cv::Size size;
  /// Scene parameter overrides. Seed 24 also runs over black space (`earth=false`).
  ParamMap overrides = {};
};

/// gtest prints a parameter it cannot format as a byte dump; give it words.
void PrintTo(const SceneCase& c, std::ostream* os) {
  *os << to_string(c.kind) << " seed " << c.seed << " " << c.size.width << "x" << c.size.height;
}

std::string case_name(const ::testing::TestParamInfo<SceneCase>& info) {
  std::string name = std::string(to_string(info.param.kind)) + "_seed" + std::to_string(info.param.seed) + "_" +
                     std::to_string(info.param.size.width) + "x" + std::to_string(info.param.size.height);
  for (const auto& [key, value] : info.param.overrides) name += "_" + key + "_" + value;
  return name;
}

class DtmOnScenes : public ::testing::TestWithParam<SceneCase> {};

TEST_P(DtmOnScenes, KeepsTheTargetAndReacquiresItAfterAnOcclusion) {
  const SceneCase& c = GetParam();
  SceneOptions options;
  // The occlusion scene hides the target in frames 120–150 and the plate clears it by frame ~163.
  options.frames = c.kind == SceneKind::occlusion ? 180 : 150;
  options.seed = c.seed;
  options.size = c.size;
  const auto scene = make_scene(c.kind, options, c.overrides);
  auto tracker = create_tracker("dtm");
  const SceneTrialResult r = run_scene_trial(*scene, *tracker);
  for (const std::string& failure : r.failures) ADD_FAILURE() << failure;
  RecordProperty("precision_at_20", std::to_string(r.precision()));
  if (c.kind == SceneKind::occlusion) {
    // The scene itself: a long complete occlusion the target comes out of.
    EXPECT_GE(r.hidden, 25);
    EXPECT_TRUE(r.visible_again.has_value());
  }
}

INSTANTIATE_TEST_SUITE_P(SatelliteAndOcclusion, DtmOnScenes,
                         ::testing::Values(SceneCase{SceneKind::satellite, 21, {640, 480}},
                                           SceneCase{SceneKind::satellite, 22, {560, 420}},
                                           SceneCase{SceneKind::satellite, 31, {960, 720}},
                                           SceneCase{SceneKind::occlusion, 23, {640, 480}},
                                           SceneCase{SceneKind::occlusion, 24, {704, 528}},
                                           SceneCase{SceneKind::occlusion, 24, {704, 528}, {{"earth", "false"}}},
                                           SceneCase{SceneKind::occlusion, 25, {512, 384}},
                                           SceneCase{SceneKind::occlusion, 31, {576, 432}},
                                           SceneCase{SceneKind::occlusion, 33, {720, 405}},
                                           SceneCase{SceneKind::occlusion, 35, {600, 450}},
                                           // In these two the plate arriving over the target is cheaper to the
                                           // ring statistics than the target's uncovered part: the window's
                                           // verified candidates keep dtm on the target (docs/dtm.md).
                                           SceneCase{SceneKind::occlusion, 105, {704, 528}},
                                           SceneCase{SceneKind::occlusion, 202, {576, 432}}),
                         case_name);

}  // namespace
}  // namespace tmtrack
