#pragma once
/// @file
/// Line and bar charts written as PNG files by gnuplot (Debian's `gnuplot-nox`, pngcairo terminal). One small
/// description of a chart serves every figure tmtrack draws: success/precision curves, per-sequence bars, speed vs
/// accuracy, the paper-style tracking figures and the servoing time series.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tmtrack {

/// One curve or point set of a chart. A point with a non-finite x or y (a lost frame) is not drawn and breaks
/// the line there: the curve is not joined across it.
struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  enum class Style { lines, points, lines_points, steps, markers } style = Style::lines;  ///< markers: large points
};

/// A text written beside the point (x, y) of a chart, e.g. a tracker's name beside its marker.
struct PointLabel {
  std::string text;
  double x = 0.0;
  double y = 0.0;
};

/// A chart with numeric axes.
struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::optional<std::pair<double, double>> x_range;
  std::optional<std::pair<double, double>> y_range;
  bool log_x = false;
  std::vector<Series> series;
  std::vector<PointLabel> labels;  ///< drawn beside their points (points outside the axes' ranges are left out)
  int width_px = 900;
  int height_px = 600;
};

/// A grouped bar chart: one group per category, one bar per series in each group.
struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<std::pair<std::string, std::vector<double>>> series;  ///< label, one value per category
  std::optional<std::pair<double, double>> y_range;
  int width_px = 1200;
  int height_px = 600;
};

/// The gnuplot script `write_png` runs for `chart`, drawing into `png` (exposed so that tests can read what is drawn).
std::string gnuplot_script(const LineChart& chart, const std::filesystem::path& png);

/// Writes `chart` to `png` (atomically). Throws `Error` when gnuplot is missing or fails, naming the file.
void write_png(const LineChart& chart, const std::filesystem::path& png);
void write_png(const BarChart& chart, const std::filesystem::path& png);

/// True when the `gnuplot` program can be run.
bool plotting_available();

}  // namespace tmtrack
