// The registry of parameter sections sits at the top of the library, where its layers meet: it names the trackers
// (track), the detector (detect), the simulations (servo, sim) and the camera, none of which core may know.
#include "tmtrack/sections.hpp"

#include <functional>
#include <string>

#include "tmtrack/camera/angles.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/detect/detector.hpp"
#include "tmtrack/servo/pd_controller.hpp"
#include "tmtrack/servo/rover.hpp"
#include "tmtrack/servo/rover_loop.hpp"
#include "tmtrack/servo/tsr_approach.hpp"
#include "tmtrack/sim/ground.hpp"
#include "tmtrack/sim/satellite.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

using Lister = std::function<std::vector<ParamEntry>(const ParamMap&)>;

struct Section {
  SectionInfo info;
  Lister list;
};

template <class P>
Lister lister(std::string_view name) {
  return [name](const ParamMap& overrides) {
    P params;
    apply_params(params, overrides, name);
    params.validate();
    return param_entries(params);
  };
}

const std::vector<Section>& sections() {
  static const std::vector<Section> all = [] {
    std::vector<Section> v;
    for (const TrackerInfo& t : available_trackers()) {
      const std::string_view name = t.name;
      v.push_back({{name, t.description, true}, [name](const ParamMap& o) { return tracker_params(name, o); }});
    }
    v.push_back({{"detector", "moving-object detector (tmtrack detect, detector-started tracks, rtm's correction)"},
                 lister<DetectorParams>("detector")});
    v.push_back({{"servo", "closed-loop TSR approach simulation (tmtrack servo)"}, lister<TsrApproachParams>("servo")});
    v.push_back({{"pd", "PD controller with dead zone, one axis (Cai et al. 2015, Eq. 19; tmtrack servo)"},
                 lister<PdParams>("pd")});
    v.push_back({{"rover", "closed-loop rover simulation (tmtrack rover)"}, lister<RoverLoopParams>("rover")});
    v.push_back(
        {{"follow", "the rover's follower controller (tmtrack rover follow)"}, lister<FollowerParams>("follow")});
    v.push_back(
        {{"avoid", "the rover's velocity-obstacle avoidance (tmtrack rover avoid)"}, lister<AvoidParams>("avoid")});
    v.push_back({{"satellite", "synthetic scene: TSR-like satellite before the Earth (synth:satellite)"},
                 lister<SatelliteSceneParams>("satellite")});
    v.push_back({{"occlusion", "synthetic scene: the satellite scene plus an occluding plate (synth:occlusion)"},
                 lister<OcclusionSceneParams>("occlusion")});
    v.push_back({{"ground", "synthetic scene: rover camera over a ground plane, a moving crate (synth:ground)"},
                 lister<GroundSceneParams>("ground")});
    v.push_back({{"camera", "camera sensor for bearing angles (--camera FILE; Cai et al. 2015, Eq. 17-18)"},
                 lister<SensorSpec>("camera")});
    return v;
  }();
  return all;
}

}  // namespace

std::span<const SectionInfo> param_sections() {
  static const std::vector<SectionInfo> infos = [] {
    std::vector<SectionInfo> v;
    for (const Section& s : sections()) v.push_back(s.info);
    return v;
  }();
  return infos;
}

std::vector<ParamEntry> section_params(std::string_view name, const ParamMap& overrides) {
  for (const Section& s : sections()) {
    if (s.info.name == name) return s.list(overrides);
  }
  std::string known;
  for (const Section& s : sections()) known += (known.empty() ? "" : ", ") + std::string(s.info.name);
  throw Error("unknown parameter section '" + std::string(name) + "'; the sections are " + known,
              ErrorKind::unknown_name);
}

}  // namespace tmtrack
