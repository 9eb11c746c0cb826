#include "tmtrack/io/track_csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {
namespace {

std::string num(double v, const char* format = "%.3f") {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

double parse_double(const std::string& s) {
  if (s == "nan" || s.empty()) return NAN;
  double v = NAN;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size()) throw Error("'" + s + "' is not a number");
  return v;
}

Status parse_status(const std::string& s) {
  for (Status st : {Status::tracking, Status::coasting, Status::lost, Status::reacquired}) {
    if (to_string(st) == s) return st;
  }
  throw Error("'" + s + "' is not a status");
}

}  // namespace

std::string track_csv_header(std::span<const std::string_view> extra_columns) {
  std::string header =
      "frame,name,x,y,w,h,cx,cy,score,status,update_ms,decode_ms,predicted_x,predicted_y,measured_x,measured_y,"
      "velocity_x,velocity_y,cost,dis,template_updated,error";
  for (std::string_view column : extra_columns) header += "," + std::string(column);
  return header + "\n";
}

std::string track_csv_row(const FrameRecord& f, std::span<const double> extra_values) {
  const TrackResult& r = f.result;
  const Box b = r.box.value_or(Box{NAN, NAN, NAN, NAN});
  const Point c = r.centre();
  const double dis = is_finite(r.predicted) && is_finite(r.measured) ? distance(r.predicted, r.measured) : NAN;
  std::string name = f.name, error = f.error;
  for (std::string* s : {&name, &error}) {
    for (char& ch : *s) {
      if (ch == ',' || ch == '\n' || ch == '\r' || ch == '"') ch = ' ';
    }
  }
  std::string row = std::to_string(f.index + 1) + "," + name;
  for (double v : {b.x, b.y, b.width, b.height, c.x, c.y}) row += "," + num(v);
  row += "," + num(r.score, "%.4f") + "," + std::string(to_string(r.status));
  row += "," + num(r.update_ms, "%.4f") + "," + num(f.decode_ms, "%.4f");
  for (double v : {r.predicted.x, r.predicted.y, r.measured.x, r.measured.y, r.velocity.x, r.velocity.y}) {
    row += "," + num(v);
  }
  row += "," + num(r.cost, "%.6g") + "," + num(dis) + "," + (r.template_updated ? "1" : "0") + "," + error;
  for (double v : extra_values) row += "," + num(v, "%.6g");
  return row + "\n";
}

std::vector<TrackCsvRow> read_track_csv(const std::filesystem::path& path, std::vector<std::string>* extra_columns) {
  static constexpr std::size_t kColumns = 22;  // frame ... error
  const std::string text = read_text_file(path);
  std::vector<TrackCsvRow> rows;
  std::size_t start = 0, line_number = 0;
  if (extra_columns) extra_columns->clear();
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::size_t a = 0;
    while (true) {
      const std::size_t comma = line.find(',', a);
      cells.push_back(line.substr(a, comma == std::string::npos ? std::string::npos : comma - a));
      if (comma == std::string::npos) break;
      a = comma + 1;
    }
    if (line_number == 1) {
      if (extra_columns && cells.size() > kColumns) extra_columns->assign(cells.begin() + kColumns, cells.end());
      continue;
    }
    try {
      if (cells.size() < 21) throw Error("expected 22 columns, found " + std::to_string(cells.size()));
      TrackCsvRow r;
      r.frame = static_cast<std::size_t>(parse_double(cells[0]));
      const Box b{parse_double(cells[2]), parse_double(cells[3]), parse_double(cells[4]), parse_double(cells[5])};
      if (b.valid()) r.box = b;
      r.score = parse_double(cells[8]);
      r.status = parse_status(cells[9]);
      r.update_ms = parse_double(cells[10]);
      r.predicted = {parse_double(cells[12]), parse_double(cells[13])};
      r.measured = {parse_double(cells[14]), parse_double(cells[15])};
      r.cost = parse_double(cells[18]);
      r.template_updated = cells[20] == "1";
      for (std::size_t i = kColumns; i < cells.size(); ++i) r.extra.push_back(parse_double(cells[i]));
      rows.push_back(r);
    } catch (const Error& e) {
      throw Error(path.string() + ":" + std::to_string(line_number) + ": " + e.what());
    }
  }
  return rows;
}

}  // namespace tmtrack
