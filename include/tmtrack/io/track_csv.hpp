#pragma once
/// @file
/// The per-frame CSV of a run (`tmtrack track --csv`, and `<sequence>_frames.csv` in evaluations): one row per frame
/// with every field of `TrackResult`, 0-based pixels, NaN where a tracker has no value. Columns:
/// `frame` (1-based), `name`, `x,y,w,h`, `cx,cy`, `score`, `status`, `update_ms`, `decode_ms`,
/// `predicted_x,predicted_y`, `measured_x,measured_y`, `velocity_x,velocity_y`, `cost`,
/// `dis` (distance predicted–measured, Cai et al. 2015 Section 2.4), `template_updated` (0/1), `error`, then any
/// extra numeric columns the caller adds (e.g. `alpha_deg,beta_deg` from `tmtrack track --camera`).

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tmtrack/track/run.hpp"

namespace tmtrack {

/// The header line (with newline), with `extra_columns` appended after `error`.
std::string track_csv_header(std::span<const std::string_view> extra_columns = {});
/// One row (with newline) for `record`, with `extra_values` appended after `error` (NaN written as `nan`, 6
/// significant digits); give as many values as the header has extra columns.
std::string track_csv_row(const FrameRecord& record, std::span<const double> extra_values = {});

/// One parsed row of a track CSV (the numeric columns used by reports).
struct TrackCsvRow {
  std::size_t frame = 0;
  std::optional<Box> box;
  double score = 0.0;
  Status status = Status::lost;
  double update_ms = 0.0;
  Point predicted = kNoPoint;
  Point measured = kNoPoint;
  double cost = 0.0;
  bool template_updated = false;
  /// The extra numeric columns after `error`, in the header's order (NaN for `nan` or an empty cell).
  std::vector<double> extra;
};

/// Parses a track CSV. When `extra_columns` is given, it receives the names of the extra columns after `error`
/// (the header's). Throws `Error` naming the path and line on a malformed row.
std::vector<TrackCsvRow> read_track_csv(const std::filesystem::path& path,
                                        std::vector<std::string>* extra_columns = nullptr);

}  // namespace tmtrack
