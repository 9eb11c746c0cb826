#include "tmtrack/eval/plot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace fs = std::filesystem;
namespace {

/// gnuplot string literal: single quotes, with embedded quotes doubled.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string header(const std::string& title, int w, int h, const fs::path& out) {
  std::ostringstream s;
  s << "set terminal pngcairo size " << w << "," << h << " font 'DejaVu Sans,11' noenhanced\n"
    << "set output " << quoted(out.string()) << "\n"
    << "set title " << quoted(title) << "\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set key outside right top box opaque\n"
    << "set datafile missing 'NaN'\n";
  return s.str();
}

std::string range(const char* axis, const std::optional<std::pair<double, double>>& r) {
  if (!r) return "";
  return std::string("set ") + axis + "range [" + number(r->first) + ":" + number(r->second) + "]\n";
}

/// Runs gnuplot on `script`, writing to `png` via a temporary file that is renamed on success.
void run_gnuplot(const std::string& script_body, const fs::path& png, const std::string& title_for_errors) {
  std::error_code ec;
  if (!png.parent_path().empty()) fs::create_directories(png.parent_path(), ec);
  fs::path tmp_png = png;
  tmp_png += ".partial";
  fs::path script = png;
  script += ".gp";
  {
    std::ofstream out(script);
    if (!out) throw Error("cannot write '" + script.string() + "'; choose a writable output folder");
    out << script_body;
  }
  const std::string command = "gnuplot " + quoted(script.string()) + " 2>&1";
  std::string output;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw Error("cannot run gnuplot; install it (apt-get install gnuplot-nox)");
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  fs::remove(script, ec);
  if (status != 0 || !fs::exists(tmp_png, ec)) {
    fs::remove(tmp_png, ec);
    throw Error("gnuplot failed on the chart '" + title_for_errors + "' (" + png.string() +
                "): " + (output.empty() ? "is gnuplot installed? apt-get install gnuplot-nox" : output));
  }
  fs::rename(tmp_png, png, ec);
  if (ec) throw Error("cannot write '" + png.string() + "': " + ec.message());
}

const char* style_of(Series::Style s) {
  switch (s) {
    case Series::Style::lines: return "lines lw 2";
    case Series::Style::points: return "points pt 7 ps 0.6";
    case Series::Style::lines_points: return "linespoints lw 2 pt 7 ps 0.5";
    case Series::Style::steps: return "steps lw 2";
    case Series::Style::markers: return "points pt 7 ps 1.8";
  }
  return "lines";
}

}  // namespace

bool plotting_available() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

std::string gnuplot_script(const LineChart& chart, const fs::path& png) {
  std::ostringstream s;
  s << header(chart.title, chart.width_px, chart.height_px, png) << "set xlabel " << quoted(chart.x_label) << "\n"
    << "set ylabel " << quoted(chart.y_label) << "\n"
    << range("x", chart.x_range) << range("y", chart.y_range) << (chart.log_x ? "set logscale x\n" : "");
  // Series without a single finite point are left out (gnuplot rejects a plot whose every data set is empty).
  std::vector<std::size_t> drawable;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& se = chart.series[i];
    for (std::size_t k = 0; k < se.x.size() && k < se.y.size(); ++k) {
      if (std::isfinite(se.x[k]) && std::isfinite(se.y[k])) {
        drawable.push_back(i);
        break;
      }
    }
  }
  if (drawable.empty()) {
    s << (chart.x_range ? "" : "set xrange [0:1]\n") << (chart.y_range ? "" : "set yrange [0:1]\n")
      << "set label 1 'no data' at graph 0.5, graph 0.5 center\nplot NaN notitle\n";
  } else {
    // Inline data blocks keep the chart one self-contained script.
    for (std::size_t i : drawable) {
      const Series& se = chart.series[i];
      s << "$d" << i << " << EOD\n";
      bool broken = true;
      for (std::size_t k = 0; k < se.x.size() && k < se.y.size(); ++k) {
        if (std::isfinite(se.x[k]) && std::isfinite(se.y[k])) {
          s << number(se.x[k]) << " " << number(se.y[k]) << "\n";
          broken = false;
        } else if (!broken) {
          s << "\n";  // a blank line ends the line segment: gnuplot does not join across it
          broken = true;
        }
      }
      s << "EOD\n";
    }
    for (std::size_t n = 0; n < chart.labels.size(); ++n) {
      const PointLabel& l = chart.labels[n];
      if (!std::isfinite(l.x) || !std::isfinite(l.y)) continue;
      s << "set label " << (n + 2) << " " << quoted(l.text) << " at " << number(l.x) << "," << number(l.y)
        << " offset 1.2,0.6 front\n";
    }
    s << "plot ";
    for (std::size_t n = 0; n < drawable.size(); ++n) {
      const std::size_t i = drawable[n];
      s << (n ? ", " : "") << "$d" << i << " using 1:2 with " << style_of(chart.series[i].style) << " title "
        << quoted(chart.series[i].label);
    }
    s << "\n";
  }
  return s.str();
}

void write_png(const LineChart& chart, const fs::path& png) {
  fs::path tmp = png;
  tmp += ".partial";
  run_gnuplot(gnuplot_script(chart, tmp), png, chart.title);
}

void write_png(const BarChart& chart, const fs::path& png) {
  fs::path tmp = png;
  tmp += ".partial";
  std::ostringstream s;
  s << header(chart.title, chart.width_px, chart.height_px, tmp) << "set ylabel " << quoted(chart.y_label) << "\n"
    << range("y", chart.y_range)
    << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.85 border -1\n"
    << "set boxwidth 0.9\nset xtics rotate by -35 scale 0\n";
  s << "$bars << EOD\n";
  for (std::size_t c = 0; c < chart.categories.size(); ++c) {
    std::string category = chart.categories[c];  // data strings take double quotes in gnuplot
    std::erase(category, '"');
    s << '"' << category << '"';
    for (const auto& [label, values] : chart.series) s << " " << number(c < values.size() ? values[c] : NAN);
    s << "\n";
  }
  if (chart.categories.empty()) s << "'none' NaN\n";
  s << "EOD\nplot ";
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    s << (i ? ", " : "") << "$bars using " << (i + 2) << (i == 0 ? ":xtic(1)" : "") << " title "
      << quoted(chart.series[i].first);
  }
  if (chart.series.empty()) s << "NaN notitle";
  s << "\n";
  run_gnuplot(s.str(), png, chart.title);
}

}  // namespace tmtrack
