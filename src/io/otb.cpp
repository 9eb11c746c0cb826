#include "tmtrack/io/otb.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {
namespace {

bool is_separator(char c) { return c == ',' || c == '\t' || c == ' ' || c == ';'; }

/// Parses one number; accepts "nan"/"NaN" (std::from_chars does).
bool parse_number(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc{} && end == token.data() + token.size();
}

}  // namespace

BoxSequence parse_otb_boxes(std::string_view text, std::string_view origin) {
  BoxSequence boxes;
  std::size_t line_number = 0;
  std::size_t pending_blank = 0;  // blank lines are allowed only at the end
  while (!text.empty()) {
    const std::size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);

    std::array<double, 4> v{};
    std::size_t count = 0;
    std::size_t i = 0;
    bool bad_token = false;
    std::string_view bad;
    while (i < line.size()) {
      while (i < line.size() && is_separator(line[i])) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && !is_separator(line[j])) ++j;
      const std::string_view token = line.substr(i, j - i);
      double value = 0.0;
      if (!parse_number(token, value)) {
        bad_token = true;
        bad = token;
        break;
      }
      if (count < 4) v[count] = value;
      ++count;
      i = j;
    }
    if (count == 0 && !bad_token) {
      ++pending_blank;
      continue;
    }
    if (pending_blank > 0) {
      throw Error(std::string(origin) + ":" + std::to_string(line_number - 1) +
                  ": empty line inside the box list; every frame needs a line (use nan,nan,nan,nan for no box)");
    }
    if (bad_token) {
      throw Error(std::string(origin) + ":" + std::to_string(line_number) + ": '" + std::string(bad) +
                  "' is not a number; expected x,y,w,h");
    }
    if (count != 4) {
      throw Error(std::string(origin) + ":" + std::to_string(line_number) + ": expected 4 values x,y,w,h, found " +
                  std::to_string(count));
    }
    const Box box{v[0] - 1.0, v[1] - 1.0, v[2], v[3]};
    boxes.push_back(box.valid() ? std::optional<Box>(box) : std::nullopt);
  }
  return boxes;
}

BoxSequence read_otb_boxes(const std::filesystem::path& path) {
  return parse_otb_boxes(read_text_file(path), path.string());
}

namespace {

/// One value of a box: four decimals with trailing zeros trimmed ("12", "12.5"), as OTB's files read. A non-zero
/// value that four decimals would print as 0 (a width of 1e-9 px) is printed exactly instead (%.17g), so a valid
/// box never comes back as a zero-size, invalid one.
std::string format_value(double v) {
  char buf[64];
  if (v != 0.0 && std::abs(v) < 5e-5) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.4f", v);
  std::string_view token(buf);
  while (token.back() == '0') token.remove_suffix(1);
  if (token.back() == '.') token.remove_suffix(1);
  if (token == "-0") token = "0";
  return std::string(token);
}

}  // namespace

std::string format_otb_box(const std::optional<Box>& box) {
  if (!box || !box->valid()) return "nan,nan,nan,nan";
  return format_value(box->x + 1.0) + ',' + format_value(box->y + 1.0) + ',' + format_value(box->width) + ',' +
         format_value(box->height);
}

std::string format_otb_boxes(const BoxSequence& boxes) {
  std::string out;
  for (const auto& b : boxes) out += format_otb_box(b) + "\n";
  return out;
}

}  // namespace tmtrack
