#pragma once
// Internal: deterministic randomness for the synthetic scenes. Every random choice derives from the scene seed
// through `mix`, so frames can be rendered in any order and two runs agree bit for bit.

#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace tmtrack::sim {

/// SplitMix64 finaliser: a well-mixed 64-bit value from `x`.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// A seed for one purpose (`stream`) and index (e.g. a frame number) of a scene seeded with `seed`.
constexpr std::uint64_t mix(std::uint64_t seed, std::uint64_t stream, std::uint64_t index = 0) {
  return splitmix64(splitmix64(splitmix64(seed) ^ stream) ^ index);
}

/// Named streams, so that adding one never shifts another.
enum Stream : std::uint64_t {
  kStars = 1,
  kSatelliteNoise = 2,
  kTexture = 3,
  kClutter = 4,
  kGroundNoise = 5,
  kPanelCells = 6,
};

/// A cv::RNG seeded for `stream`/`index` (cv::RNG treats state 0 specially; map it away).
inline cv::RNG make_rng(std::uint64_t seed, std::uint64_t stream, std::uint64_t index = 0) {
  const std::uint64_t s = mix(seed, stream, index);
  return cv::RNG(s == 0 ? 1 : s);
}

/// A uniform value in [0, 1) from the integer lattice point (i, j) and `key`.
inline double lattice_value(std::int64_t i, std::int64_t j, std::uint64_t key) {
  const std::uint64_t h = mix(key, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

/// Smooth value noise in [-1, 1] at (x, y) in lattice units (C1-continuous, smoothstep interpolation).
inline double value_noise(double x, double y, std::uint64_t key) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx);
  const auto j = static_cast<std::int64_t>(fy);
  const double tx = x - fx;
  const double ty = y - fy;
  const double sx = tx * tx * (3.0 - 2.0 * tx);
  const double sy = ty * ty * (3.0 - 2.0 * ty);
  const double v00 = lattice_value(i, j, key);
  const double v10 = lattice_value(i + 1, j, key);
  const double v01 = lattice_value(i, j + 1, key);
  const double v11 = lattice_value(i + 1, j + 1, key);
  const double top = v00 + (v10 - v00) * sx;
  const double bottom = v01 + (v11 - v01) * sx;
  return 2.0 * (top + (bottom - top) * sy) - 1.0;
}

}  // namespace tmtrack::sim
