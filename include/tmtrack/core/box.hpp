#pragma once
/// @file
/// The box convention of tmtrack, stated once.
///
/// - A box is `x, y, width, height` in pixels with a top-left origin. Inside the library it is **0-based**: the
///   top-left pixel of an image is the unit square [0,1)×[0,1), so a box covering exactly that pixel is {0,0,1,1}.
/// - OTB files (ground truth, results) are **1-based**; the conversion happens only at file I/O
///   (`io/otb.hpp`), by subtracting / adding 1 to x and y.
/// - The centre is `(x + width/2, y + height/2)` in continuous pixel coordinates. The OTB MATLAB toolkit uses
///   `x + (width-1)/2`; since both boxes of a comparison use the same convention, centre *errors* are identical.
/// - Coordinates are `double` so sub-pixel positions survive; an image pixel index is `floor(coordinate)`.

#include <cmath>
#include <limits>
#include <optional>

#include <opencv2/core/types.hpp>

namespace tmtrack {

/// A point in continuous 0-based pixel coordinates.
struct Point {
  double x = 0.0;
  double y = 0.0;

  friend bool operator==(const Point&, const Point&) = default;
};

/// A point whose coordinates are NaN: "no value" in optional per-frame fields (e.g. no prediction yet).
inline constexpr Point kNoPoint{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};

/// True when both coordinates are finite.
inline bool is_finite(const Point& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

/// Euclidean distance between two points.
inline double distance(const Point& a, const Point& b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// An axis-aligned box, 0-based, `x, y` = top-left corner, in pixels.
struct Box {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;

  /// The centre `(x + width/2, y + height/2)`.
  [[nodiscard]] Point centre() const { return {x + width / 2.0, y + height / 2.0}; }
  [[nodiscard]] double area() const { return width * height; }
  /// True when all four values are finite and width and height are positive.
  [[nodiscard]] bool valid() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(width) && std::isfinite(height) && width > 0.0 &&
           height > 0.0;
  }
  /// The box of the same size centred on `c`.
  [[nodiscard]] Box centred_at(const Point& c) const { return {c.x - width / 2.0, c.y - height / 2.0, width, height}; }
  /// The box rounded to whole pixels (top-left rounded, size rounded, at least 1×1).
  [[nodiscard]] cv::Rect to_rect() const;
  [[nodiscard]] cv::Rect2d to_rect2d() const { return {x, y, width, height}; }
  static Box from_rect(const cv::Rect2d& r) { return {r.x, r.y, r.width, r.height}; }

  friend bool operator==(const Box&, const Box&) = default;
};

/// True when `box` is valid and lies entirely inside an image of `image_size` (touching the border is allowed).
bool inside(const Box& box, cv::Size image_size);

/// Intersection over union of two boxes (0 when either is invalid or they do not overlap).
double iou(const Box& a, const Box& b);

/// The part of `box` inside an image of `image_size` (may be invalid when they do not overlap).
Box clip(const Box& box, cv::Size image_size);

}  // namespace tmtrack
