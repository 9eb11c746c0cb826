// DtmParams: validation, the paper preset and the parts' parameter structs (the fields and their meaning are in
// include/tmtrack/track/dtm.hpp).
#include <array>
#include <string>

#include "tmtrack/match/rings.hpp"
#include "tmtrack/track/dtm.hpp"

namespace tmtrack {

void DtmParams::validate() const {
  criterion_params().validate();
  require(window_scale >= 1.0, "dtm.window_scale", window_scale, ">= 1");
  require(coarse_step >= 0, "dtm.coarse_step", coarse_step, ">= 0 (0 = automatic)");
  require(coarse_candidates >= 1, "dtm.coarse_candidates", coarse_candidates, ">= 1");
  predictor_params().validate();
  require(blend_weight >= 0.0 && blend_weight <= 1.0, "dtm.blend_weight", blend_weight, "in [0, 1]");
  require(scale_step > 0.0 && scale_step <= 0.5, "dtm.scale_step", scale_step, "in (0, 0.5]");
  require(scale_rate > 0.0 && scale_rate <= 1.0, "dtm.scale_rate", scale_rate, "in (0, 1]");
  require(distance_threshold >= 0.0, "dtm.distance_threshold", distance_threshold, ">= 0 (0 = automatic)");
  require(similarity_threshold >= 0.0, "dtm.similarity_threshold", similarity_threshold, ">= 0 (0 = automatic)");
  require(occlusion_threshold >= 0.0, "dtm.occlusion_threshold", occlusion_threshold, ">= 0 (0 = automatic)");
  require(calibration_frames >= 5, "dtm.calibration_frames", calibration_frames, ">= 5");
  require(occlusion_ratio > 1.0, "dtm.occlusion_ratio", occlusion_ratio, "> 1");
  require(update_ratio >= 1.0, "dtm.update_ratio", update_ratio, ">= 1");
  require(max_coasting_frames >= 0, "dtm.max_coasting_frames", max_coasting_frames, ">= 0 (0 = no limit)");
  require(max_template == 0 || max_template >= kMinRingTemplateSize, "dtm.max_template", max_template,
          ">= " + std::to_string(kMinRingTemplateSize) + " (0 = off)");
}

template <>
std::span<const std::string_view> enum_names<DtmPreset>() {
  static constexpr std::array<std::string_view, 2> names = {"tmtrack", "paper"};
  return names;
}

DtmParams DtmParams::effective() const {
  DtmParams p = *this;
  if (preset == DtmPreset::paper) {
    p.verify = false;
    p.global_check = false;
    p.refine = false;
    p.turned_proposal = false;
    p.window_covers_last = false;
    p.robust_update = false;
    p.align_update = false;
    p.anchor_update = false;
    p.predict_turn = false;
    p.hold_distinct = false;
    p.scale = false;
    p.pyramid = false;
    p.max_template = 0;
    p.target_model = false;
    p.reacquire_search = SearchStrategy::coarse_to_fine;
    // The criterion and the search as printed (Sections 2.1, 2.2).
    p.ring_dipole = false;
    p.gradient = GradientOperator::central_difference;
    p.ring_weights = RingWeighting::pixels;
    p.subpixel = false;
    p.coarse_candidates = 1;
    p.fine_square = FineSquare::one_step;
    // Section 2.4.1 (a): coast on the prediction "until the tracking sequence becomes fine", with no frame limit.
    p.max_coasting_frames = 0;
  }
  return p;
}

RingCriterionParams DtmParams::criterion_params() const {
  RingCriterionParams p;
  p.criterion = criterion;
  p.grey_weight = grey_weight;
  p.gradient_weight = gradient_weight;
  p.ring_dipole = ring_dipole;
  p.gradient = gradient;
  p.ring_weights = ring_weights;
  return p;
}

PredictorParams DtmParams::predictor_params() const { return {linear_points, quadratic_points, linear_weight}; }

}  // namespace tmtrack
