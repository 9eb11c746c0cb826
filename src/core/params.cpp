#include "tmtrack/core/params.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace tmtrack {
namespace {

std::string format_double(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::to_string(v);
}

class EntryCollector final : public FieldVisitor {
 public:
  std::vector<ParamEntry> entries;

 protected:
  void on_field(std::string_view name, double& value, const FieldDoc& doc) override {
    add(name, format_double(value), "number", doc);
  }
  void on_field(std::string_view name, int& value, const FieldDoc& doc) override {
    add(name, std::to_string(value), "integer", doc);
  }
  void on_field(std::string_view name, bool& value, const FieldDoc& doc) override {
    add(name, value ? "true" : "false", "bool", doc);
  }
  void on_field(std::string_view name, std::string& value, const FieldDoc& doc) override {
    add(name, value, "string", doc);
  }
  void on_choice(std::string_view name, int& index, std::span<const std::string_view> choices,
                 const FieldDoc& doc) override {
    const bool known = index >= 0 && static_cast<std::size_t>(index) < choices.size();
    add(name, known ? std::string(choices[index]) : std::to_string(index), "string", doc);
    for (auto c : choices) entries.back().choices.emplace_back(c);
  }

 private:
  void add(std::string_view name, std::string value, const char* kind, const FieldDoc& doc) {
    entries.push_back({std::string(name),
                       std::move(value),
                       kind,
                       std::string(doc.meaning),
                       std::string(doc.unit),
                       std::string(doc.range),
                       {}});
  }
};

class MapApplier final : public FieldVisitor {
 public:
  MapApplier(const ParamMap& values, std::string_view section) : values_(values), section_(section) {}

  /// Throws for any key of the map that no field consumed.
  void check_all_used() const;

 protected:
  void on_field(std::string_view name, double& value, const FieldDoc& /*doc*/) override {
    if (const auto* text = find(name)) {
      double parsed = 0.0;
      const auto* first = text->data();
      const auto* last = first + text->size();
      auto [end, ec] = std::from_chars(first, last, parsed);
      if (ec != std::errc{} || end != last || !std::isfinite(parsed)) fail(name, *text, "a finite number");
      value = parsed;
    }
  }
  void on_field(std::string_view name, int& value, const FieldDoc& doc) override {
    if (const auto* text = find(name)) {
      int parsed = 0;
      const auto* first = text->data();
      const auto* last = first + text->size();
      auto [end, ec] = std::from_chars(first, last, parsed);
      if (ec == std::errc::result_out_of_range && end == last) {
        // A whole number too large for the field: say what the field accepts, not that it is no integer.
        fail(name, *text,
             doc.range.empty() ? "an integer in [" + std::to_string(std::numeric_limits<int>::min()) + ", " +
                                     std::to_string(std::numeric_limits<int>::max()) + "]"
                               : "an integer " + std::string(doc.range));
      }
      if (ec != std::errc{} || end != last) fail(name, *text, "an integer");
      value = parsed;
    }
  }
  void on_field(std::string_view name, bool& value, const FieldDoc& /*doc*/) override {
    if (const auto* text = find(name)) {
      if (*text == "true" || *text == "1" || *text == "on" || *text == "yes") {
        value = true;
      } else if (*text == "false" || *text == "0" || *text == "off" || *text == "no") {
        value = false;
      } else {
        fail(name, *text, "true or false");
      }
    }
  }
  void on_field(std::string_view name, std::string& value, const FieldDoc& /*doc*/) override {
    if (const auto* text = find(name)) value = *text;
  }
  void on_choice(std::string_view name, int& index, std::span<const std::string_view> choices,
                 const FieldDoc& /*doc*/) override {
    if (const auto* text = find(name)) {
      for (std::size_t i = 0; i < choices.size(); ++i) {
        if (choices[i] == *text) {
          index = static_cast<int>(i);
          return;
        }
      }
      std::string rule = "one of";
      for (auto c : choices) rule += " " + std::string(c);
      fail(name, *text, rule);
    }
  }

 private:
  const std::string* find(std::string_view name) {
    seen_.emplace_back(name);
    auto it = values_.find(name);
    return it == values_.end() ? nullptr : &it->second;
  }
  [[noreturn]] void fail(std::string_view name, const std::string& text, std::string_view rule) const {
    throw Error("parameter " + std::string(section_) + "." + std::string(name) + " must be " + std::string(rule) +
                    ", got '" + text + "'",
                ErrorKind::invalid_value);
  }

  const ParamMap& values_;
  std::string_view section_;
  std::vector<std::string> seen_;
};

void MapApplier::check_all_used() const {
  for (const auto& [key, text] : values_) {
    bool used = false;
    for (const auto& n : seen_) used = used || n == key;
    if (!used) {
      std::ostringstream msg;
      msg << "unknown parameter '" << section_ << "." << key << "'; known parameters of " << section_ << ":";
      for (const auto& n : seen_) msg << " " << n;
      throw Error(msg.str(), ErrorKind::unknown_name);
    }
  }
}

}  // namespace

namespace detail {

std::vector<ParamEntry> collect_entries(const std::function<void(FieldVisitor&)>& visit) {
  EntryCollector collector;
  visit(collector);
  return std::move(collector.entries);
}

void apply_map(const std::function<void(FieldVisitor&)>& visit, const ParamMap& values, std::string_view section) {
  MapApplier applier(values, section);
  visit(applier);
  applier.check_all_used();
}

}  // namespace detail

void require(bool ok, std::string_view field, double value, std::string_view rule) {
  if (!ok) {
    throw Error(std::string(field) + " must be " + std::string(rule) + ", got " + format_double(value),
                ErrorKind::invalid_value);
  }
}

}  // namespace tmtrack
