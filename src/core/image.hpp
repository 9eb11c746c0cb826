#pragma once
// Internal image helpers shared by the trackers and matchers.

#include <opencv2/core/mat.hpp>

namespace tmtrack {

/// The frame as 8-bit grey: the frame itself when it is already one channel, else a BGR→grey conversion.
cv::Mat to_grey(const cv::Mat& frame);

/// The part `rect` of the image `grey` (8-bit, one channel) resampled by `k` > 0 (output pixels per input pixel),
/// pixel centres aligned: output pixel (x, y) of `rect` samples the input at ((x + rect.x + ½)/k − ½, (y + rect.y +
/// ½)/k − ½), the input's edge repeated. The kernel is separable, a tent of half-width max(1, 1/k) input pixels:
/// bilinear interpolation when enlarging, and when reducing a tent as wide as an output pixel, so the output does
/// not alias. `rect` is in output coordinates; the output is 8-bit, rect.size(). `input_origin`: where `grey`'s
/// pixel (0, 0) lies in the input's coordinates (a part of a larger image).
cv::Mat resample(const cv::Mat& grey, const cv::Rect& rect, double k, cv::Point input_origin = {0, 0});

/// The frame as 8-bit BGR: the frame itself when it has three channels, else a grey→BGR conversion.
cv::Mat to_bgr(const cv::Mat& frame);

/// True when the frame has colour: three channels that are not equal everywhere. A grey image read as BGR (a
/// folder of grey JPEG or PNG frames, decoded with three equal channels) has none, so a tracker can treat it exactly
/// like the one-channel frame it was rendered as.
bool has_colour(const cv::Mat& frame);

}  // namespace tmtrack
