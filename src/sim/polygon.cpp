#include "sim/polygon.hpp"

#include <cmath>

namespace tmtrack::sim {
namespace {

double cross(const Point& o, const Point& a, const Point& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double signed_area(const Polygon& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Point& a = p[i];
    const Point& b = p[(i + 1) % p.size()];
    sum += a.x * b.y - b.x * a.y;
  }
  return sum / 2.0;
}

}  // namespace

Polygon box_polygon(const Box& box) {
  return {{box.x, box.y}, {box.x + box.width, box.y}, {box.x + box.width, box.y + box.height},
          {box.x, box.y + box.height}};
}

Polygon rotated_rectangle(const Point& centre, double length, double width, double angle_rad) {
  // Counter-clockwise on screen: the long axis points to (cos a, −sin a) in image coordinates (y down).
  const double ux = std::cos(angle_rad) * length / 2.0;
  const double uy = -std::sin(angle_rad) * length / 2.0;
  const double vx = std::sin(angle_rad) * width / 2.0;
  const double vy = std::cos(angle_rad) * width / 2.0;
  return {{centre.x - ux - vx, centre.y - uy - vy},
          {centre.x + ux - vx, centre.y + uy - vy},
          {centre.x + ux + vx, centre.y + uy + vy},
          {centre.x - ux + vx, centre.y - uy + vy}};
}

Polygon clip_convex(const Polygon& subject, const Polygon& clip) {
  if (subject.empty() || clip.size() < 3) return {};
  // Orient the clip polygon so that "inside" is cross >= 0.
  const double orientation = signed_area(clip) >= 0.0 ? 1.0 : -1.0;
  Polygon output = subject;
  for (std::size_t e = 0; e < clip.size() && !output.empty(); ++e) {
    const Point& a = clip[e];
    const Point& b = clip[(e + 1) % clip.size()];
    const Polygon input = output;
    output.clear();
    for (std::size_t i = 0; i < input.size(); ++i) {
      const Point& p = input[i];
      const Point& q = input[(i + 1) % input.size()];
      const double dp = orientation * cross(a, b, p);
      const double dq = orientation * cross(a, b, q);
      if (dp >= 0.0) output.push_back(p);
      if ((dp >= 0.0) != (dq >= 0.0)) {
        const double t = dp / (dp - dq);
        output.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
      }
    }
  }
  return output.size() >= 3 ? output : Polygon{};
}

double area(const Polygon& polygon) { return polygon.size() < 3 ? 0.0 : std::abs(signed_area(polygon)); }

}  // namespace tmtrack::sim
