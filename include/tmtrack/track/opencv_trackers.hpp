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
struct KcfParams {
  double detect_thresh = 0.5;          ///< detection confidence threshold, (0, 1]
  double sigma = 0.2;                  ///< Gaussian kernel bandwidth, > 0
  double lambda = 0.0001;              ///< regularisation, > 0
  double interp_factor = 0.075;        ///< model adaptation rate, [0, 1]
  double output_sigma_factor = 1.0 / 16.0;  ///< spatial bandwidth relative to target size, > 0
  bool resize = true;                  ///< downscale large targets for speed
  int max_patch_size = 80 * 80;        ///< patch area above which `resize` applies, > 0
  bool use_color_names = true;         ///< colour-names features (CN) besides grey

  void visit(FieldVisitor& v) {
    v.field("detect_thresh", detect_thresh);
    v.field("sigma", sigma);
    v.field("lambda", lambda);
    v.field("interp_factor", interp_factor);
    v.field("output_sigma_factor", output_sigma_factor);
    v.field("resize", resize);
    v.field("max_patch_size", max_patch_size);
    v.field("use_color_names", use_color_names);
  }
  void validate() const;
};

/// CSRT / CSR-DCF (Lukežič et al. 2017), `cv::TrackerCSRT`. Defaults are OpenCV's.
struct CsrtParams {
  bool use_hog = true;              ///< HOG features
  bool use_color_names = true;      ///< colour-names features
  bool use_gray = true;             ///< grey features
  bool use_segmentation = true;     ///< spatial reliability map from colour segmentation
  int template_size = 200;          ///< template side in pixels after scaling, > 0
  double filter_lr = 0.02;          ///< filter learning rate, [0, 1]
  int number_of_scales = 33;        ///< scale search levels, ≥ 1
  double psr_threshold = 0.035;     ///< peak-to-sidelobe ratio below which the update is rejected, ≥ 0

  void visit(FieldVisitor& v) {
    v.field("use_hog", use_hog);
    v.field("use_color_names", use_color_names);
    v.field("use_gray", use_gray);
    v.field("use_segmentation", use_segmentation);
    v.field("template_size", template_size);
    v.field("filter_lr", filter_lr);
    v.field("number_of_scales", number_of_scales);
    v.field("psr_threshold", psr_threshold);
  }
  void validate() const;
};

/// MIL (Babenko et al. 2009), `cv::TrackerMIL`. Defaults are OpenCV's.
struct MilParams {
  double sampler_init_in_radius = 3.0;   ///< radius of positive samples at init, > 0
  int sampler_init_max_neg_num = 65;     ///< negative samples at init, ≥ 1
  double sampler_search_win_size = 25.0; ///< search window size, > 0
  double sampler_track_in_radius = 4.0;  ///< radius of positive samples while tracking, > 0
  int sampler_track_max_pos_num = 100000;  ///< positive samples while tracking, ≥ 1
  int sampler_track_max_neg_num = 65;    ///< negative samples while tracking, ≥ 1
  int feature_set_num_features = 250;    ///< Haar features, ≥ 1

  void visit(FieldVisitor& v) {
    v.field("sampler_init_in_radius", sampler_init_in_radius);
    v.field("sampler_init_max_neg_num", sampler_init_max_neg_num);
    v.field("sampler_search_win_size", sampler_search_win_size);
    v.field("sampler_track_in_radius", sampler_track_in_radius);
    v.field("sampler_track_max_pos_num", sampler_track_max_pos_num);
    v.field("sampler_track_max_neg_num", sampler_track_max_neg_num);
    v.field("feature_set_num_features", feature_set_num_features);
  }
  void validate() const;
};

/// MOSSE (Bolme et al. 2010), `cv::legacy::TrackerMOSSE`. OpenCV exposes no parameters.
struct MosseParams {
  void visit(FieldVisitor&) {}
  void validate() const {}
};

/// Median Flow (Kalal et al. 2010), `cv::legacy::TrackerMedianFlow`. Defaults are OpenCV's.
struct MedianFlowParams {
  int points_in_grid = 10;             ///< grid side of tracked points, ≥ 2
  int window_size = 3;                 ///< Lucas–Kanade window side, ≥ 3
  int max_level = 5;                   ///< pyramid levels, ≥ 0
  double max_median_length_of_displacement_difference = 10.0;  ///< failure threshold in pixels, > 0

  void visit(FieldVisitor& v) {
    v.field("points_in_grid", points_in_grid);
    v.field("window_size", window_size);
    v.field("max_level", max_level);
    v.field("max_median_length_of_displacement_difference", max_median_length_of_displacement_difference);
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
