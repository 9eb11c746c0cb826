#pragma once
// Internal image helpers shared by the trackers and matchers.

#include <opencv2/core/mat.hpp>

namespace tmtrack {

/// The frame as 8-bit grey: the frame itself when it is already one channel, else a BGR→grey conversion.
cv::Mat to_grey(const cv::Mat& frame);

/// The frame as 8-bit BGR: the frame itself when it has three channels, else a grey→BGR conversion.
cv::Mat to_bgr(const cv::Mat& frame);

/// True when the frame has colour: three channels that are not equal everywhere. A grey image read as BGR (a
/// folder of grey JPEG or PNG frames, decoded with three equal channels) has none, so a tracker can treat it exactly
/// like the one-channel frame it was rendered as.
bool has_colour(const cv::Mat& frame);

}  // namespace tmtrack
