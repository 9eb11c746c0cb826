#pragma once
/// @file
/// Concentric rings of an N×N template (Cai et al. 2015, Section 2.1, Figure 2: "hollow annulus" structures).
///
/// Definition (the paper's Figure 2 is garbled in our copy, so tmtrack fixes one):
/// - The centre of an N×N square is its geometric centre, ((N−1)/2, (N−1)/2) in pixel indices — a pixel centre for
///   odd N, a pixel corner for even N. A pixel's radius is the Euclidean distance d of its centre from there.
/// - Only pixels inside the inscribed circle, d < N/2, take part. The corners of the square are excluded because a
///   rotation about the centre moves their content out of the square: only the inscribed disc maps onto itself.
/// - A pixel with d < N/2 belongs to ring round(d) (halves round up, i.e. ⌊d + ½⌋), so ring r is the annulus
///   r − ½ ≤ d < r + ½, one pixel wide. For even N no pixel has d < ½, and rings are renumbered from 0.
/// - This gives ⌈N/2⌉ rings: 18 for 35×35 (the paper's r = 1..18), 4 for 7×7, 18 for 36×36, 30 for 60×60.
///   Ring indices in tmtrack are 0-based: ring 0 is the paper's r = 1.

#include <span>
#include <vector>

#include <opencv2/core/types.hpp>

namespace tmtrack {

/// The smallest template side the ring layout accepts.
inline constexpr int kMinRingTemplateSize = 7;

/// One horizontal run of pixels of the inscribed disc: row `row`, columns `first_col`..`last_col` inclusive.
struct DiscRow {
  int row = 0;
  int first_col = 0;
  int last_col = 0;
};

/// The ring decomposition of an N×N square. Immutable after construction; cheap to copy.
class RingLayout {
 public:
  /// Builds the layout of an `size`×`size` square. Throws `Error` unless `size` ≥ kMinRingTemplateSize.
  explicit RingLayout(int size);

  /// N, the side of the square.
  [[nodiscard]] int size() const { return size_; }
  /// Number of rings, ⌈N/2⌉.
  [[nodiscard]] int ring_count() const { return static_cast<int>(ring_begin_.size()) - 1; }
  /// Number of pixels of the inscribed disc (the union of all rings).
  [[nodiscard]] int disc_pixel_count() const { return static_cast<int>(pixels_.size()); }
  /// Number of pixels of ring `ring` (0-based).
  [[nodiscard]] int ring_pixel_count(int ring) const { return ring_begin_[ring + 1] - ring_begin_[ring]; }
  /// The pixels (x = column, y = row inside the square) of ring `ring`, in row-major order.
  [[nodiscard]] std::span<const cv::Point> ring_pixels(int ring) const;
  /// All disc pixels, ring after ring (ring 0 first).
  [[nodiscard]] std::span<const cv::Point> pixels() const { return pixels_; }
  /// The ring of pixel (col, row) of the square, or −1 when it lies outside the inscribed disc or the square.
  [[nodiscard]] int ring_of(int col, int row) const;
  /// The disc as one run per row, top to bottom.
  [[nodiscard]] std::span<const DiscRow> disc_rows() const { return disc_rows_; }

 private:
  int size_;
  std::vector<cv::Point> pixels_;   // grouped by ring
  std::vector<int> ring_begin_;     // ring k = pixels_[ring_begin_[k], ring_begin_[k+1])
  std::vector<int> ring_index_;     // size_×size_, −1 outside the disc
  std::vector<DiscRow> disc_rows_;
};

}  // namespace tmtrack
