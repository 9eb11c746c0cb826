#pragma once
/// @file
/// OpenCV's trackers (OpenCV 4.6 + contrib) behind tmtrack's `Tracker` interface, so that every comparison runs
/// through one code path. They report `tracking` when OpenCV's `update` returns true and `lost` (no box)
/// otherwise; their score is what OpenCV exposes (KCF/CSRT/MOSSE/MIL/TLD: none — NaN; the status carries the
/// information).

#include <memory>

#include "tmtrack/core/params.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {

/// KCF (Henriques et al. 2015), `cv::TrackerKCF`. Defaults are OpenCV's.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params kcf` prints them).
struct KcfParams {
  double detect_thresh = 0.5;
  double sigma = 0.2;
  double lambda = 0.0001;
  double interp_factor = 0.075;
  double output_sigma_factor = 1.0 / 16.0;
  bool resize = true;
  int max_patch_size = 80 * 80;
  bool use_color_names = true;

  void visit(FieldVisitor& v) {
    v.field("detect_thresh", detect_thresh, {"Detection confidence threshold, (0, 1].", "", "in (0, 1]"});
    v.field("sigma", sigma, {"Gaussian kernel bandwidth, > 0.", "", "> 0"});
    v.field("lambda", lambda, {"Regularisation, > 0.", "", "> 0"});
    v.field("interp_factor", interp_factor, {"Model adaptation rate, [0, 1].", "", "in [0, 1]"});
    v.field("output_sigma_factor", output_sigma_factor, {"Spatial bandwidth relative to target size, > 0.", "", "> 0"});
    v.field("resize", resize, {"Downscale large targets for speed.", "", ""});
    v.field("max_patch_size", max_patch_size, {"Patch area above which `resize` applies, > 0.", "", "> 0"});
    v.field("use_color_names", use_color_names, {"Colour-names features (CN) besides grey.", "", ""});
  }
  void validate() const;
};

/// CSRT / CSR-DCF (Lukežič et al. 2017), `cv::TrackerCSRT`. Defaults are OpenCV's.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params csrt` prints them).
struct CsrtParams {
  bool use_hog = true;
  bool use_color_names = true;
  bool use_gray = true;
  bool use_segmentation = true;
  int template_size = 200;
  double filter_lr = 0.02;
  int number_of_scales = 33;
  double psr_threshold = 0.035;

  void visit(FieldVisitor& v) {
    v.field("use_hog", use_hog, {"HOG features.", "", ""});
    v.field("use_color_names", use_color_names, {"Colour-names features.", "", ""});
    v.field("use_gray", use_gray, {"Grey features.", "", ""});
    v.field("use_segmentation", use_segmentation, {"Spatial reliability map from colour segmentation.", "", ""});
    v.field("template_size", template_size, {"Template side in pixels after scaling, > 0.", "px", "> 0"});
    v.field("filter_lr", filter_lr, {"Filter learning rate, [0, 1].", "", "in [0, 1]"});
    v.field("number_of_scales", number_of_scales, {"Scale search levels, ≥ 1.", "", ">= 1"});
    v.field("psr_threshold", psr_threshold,
            {"Peak-to-sidelobe ratio below which the update is rejected, ≥ 0.", "", ">= 0"});
  }
  void validate() const;
};

/// MIL (Babenko et al. 2009), `cv::TrackerMIL`. Defaults are OpenCV's.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params mil` prints them).
struct MilParams {
  double sampler_init_in_radius = 3.0;
  int sampler_init_max_neg_num = 65;
  double sampler_search_win_size = 25.0;
  double sampler_track_in_radius = 4.0;
  int sampler_track_max_pos_num = 100000;
  int sampler_track_max_neg_num = 65;
  int feature_set_num_features = 250;

  void visit(FieldVisitor& v) {
    v.field("sampler_init_in_radius", sampler_init_in_radius, {"Radius of positive samples at init, > 0.", "", "> 0"});
    v.field("sampler_init_max_neg_num", sampler_init_max_neg_num, {"Negative samples at init, ≥ 1.", "", ">= 1"});
    v.field("sampler_search_win_size", sampler_search_win_size, {"Search window size, > 0.", "", "> 0"});
    v.field("sampler_track_in_radius", sampler_track_in_radius,
            {"Radius of positive samples while tracking, > 0.", "", "> 0"});
    v.field("sampler_track_max_pos_num", sampler_track_max_pos_num,
            {"Positive samples while tracking, ≥ 1.", "", ">= 1"});
    v.field("sampler_track_max_neg_num", sampler_track_max_neg_num,
            {"Negative samples while tracking, ≥ 1.", "", ">= 1"});
    v.field("feature_set_num_features", feature_set_num_features, {"Haar features, ≥ 1.", "", ">= 1"});
  }
  void validate() const;
};

/// MOSSE (Bolme et al. 2010), `cv::legacy::TrackerMOSSE`. OpenCV exposes no parameters.
struct MosseParams {
  void visit(FieldVisitor&) {}
  void validate() const {}
};

/// Median Flow (Kalal et al. 2010), `cv::legacy::TrackerMedianFlow`. Defaults are OpenCV's.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params medianflow` prints them).
struct MedianFlowParams {
  int points_in_grid = 10;
  int window_size = 3;
  int max_level = 5;
  double max_median_length_of_displacement_difference = 10.0;

  void visit(FieldVisitor& v) {
    v.field("points_in_grid", points_in_grid, {"Grid side of tracked points, ≥ 2.", "", ">= 2"});
    v.field("window_size", window_size, {"Lucas–Kanade window side, ≥ 3.", "", ">= 3"});
    v.field("max_level", max_level, {"Pyramid levels, ≥ 0.", "", ">= 0"});
    v.field("max_median_length_of_displacement_difference", max_median_length_of_displacement_difference,
            {"Failure threshold in pixels, > 0.", "px", "> 0"});
  }
  void validate() const;
};

/// TLD (Kalal et al. 2012), `cv::legacy::TrackerTLD`. OpenCV exposes no parameters.
struct TldParams {
  void visit(FieldVisitor&) {}
  void validate() const {}
};

std::unique_ptr<Tracker> create_kcf_tracker(const KcfParams& params = {});
std::unique_ptr<Tracker> create_csrt_tracker(const CsrtParams& params = {});
std::unique_ptr<Tracker> create_mil_tracker(const MilParams& params = {});
std::unique_ptr<Tracker> create_mosse_tracker(const MosseParams& params = {});
std::unique_ptr<Tracker> create_medianflow_tracker(const MedianFlowParams& params = {});
std::unique_ptr<Tracker> create_tld_tracker(const TldParams& params = {});

}  // namespace tmtrack
