#pragma once
// Internal: exact area of the intersection of convex polygons (Sutherland–Hodgman clipping in double precision).

#include <vector>

#include "tmtrack/core/box.hpp"

namespace tmtrack::sim {

using Polygon = std::vector<Point>;

/// The four corners of an axis-aligned box, counter-clockwise in a y-up frame (any consistent order works).
Polygon box_polygon(const Box& box);

/// The corners of a rectangle centred on `centre`, sides `length` along `angle_rad` (counter-clockwise on
/// screen, image y down) and `width` across.
Polygon rotated_rectangle(const Point& centre, double length, double width, double angle_rad);

/// `subject` clipped to the convex polygon `clip` (either orientation). Empty when they do not overlap.
Polygon clip_convex(const Polygon& subject, const Polygon& clip);

/// Area of a simple polygon (absolute value of the shoelace sum).
double area(const Polygon& polygon);

}  // namespace tmtrack::sim
