#pragma once
// Sub-pixel peak location shared by the searches of src/match and src/track (internal header).

#include <algorithm>

namespace tmtrack {

/// Parabola vertex offset in [−0.5, 0.5] from the costs at −1, 0, +1 (0 when the three are not convex). For a
/// similarity's peak pass the negated scores.
inline double parabola_offset(double minus, double centre, double plus) {
  const double curvature = minus - 2.0 * centre + plus;
  if (!(curvature > 0.0)) return 0.0;
  return std::clamp(0.5 * (minus - plus) / curvature, -0.5, 0.5);
}

}  // namespace tmtrack
