#include "tmtrack/core/params.hpp"

#include <charconv>
#include <cmath>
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
  void field(std::string_view name, double& value) override {
    entries.push_back({std::string(name), format_double(value), "number"});
  }
  void field(std::string_view name, int& value) override {
    entries.push_back({std::string(name), std::to_string(value), "integer"});
  }
  void field(std::string_view name, bool& value) override {
    entries.push_back({std::string(name), value ? "true" : "false", "bool"});
  }
  void field(std::string_view name, std::string& value) override {
    entries.push_back({std::string(name), value, "string"});
  }
  void choice(std::string_view name, int& index, std::span<const std::string_view> choices) override {
    const bool known = index >= 0 && static_cast<std::size_t>(index) < choices.size();
    entries.push_back({std::string(name), known ? std::string(choices[index]) : std::to_string(index), "string"});
  }
};

class MapApplier final : public FieldVisitor {
 public:
  MapApplier(const ParamMap& values, std::string_view section) : values_(values), section_(section) {}

  void field(std::string_view name, double& value) override {
    if (const auto* text = find(name)) {
      double parsed = 0.0;
      const auto* first = text->data();
      const auto* last = first + text->size();
      auto [end, ec] = std::from_chars(first, last, parsed);
      if (ec != std::errc{} || end != last || !std::isfinite(parsed)) fail(name, *text, "a finite number");
      value = parsed;
    }
  }
  void field(std::string_view name, int& value) override {
    if (const auto* text = find(name)) {
      int parsed = 0;
      const auto* first = text->data();
      const auto* last = first + text->size();
      auto [end, ec] = std::from_chars(first, last, parsed);
      if (ec != std::errc{} || end != last) fail(name, *text, "an integer");
      value = parsed;
    }
  }
  void field(std::string_view name, bool& value) override {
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
  void field(std::string_view name, std::string& value) override {
    if (const auto* text = find(name)) value = *text;
  }
  void choice(std::string_view name, int& index, std::span<const std::string_view> choices) override {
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

  /// Throws for any key of the map that no field consumed.
  void check_all_used() const {
    for (const auto& [key, text] : values_) {
      bool used = false;
      for (const auto& n : seen_) used = used || n == key;
      if (!used) {
        std::ostringstream msg;
        msg << "unknown parameter '" << section_ << "." << key << "'; known parameters of " << section_ << ":";
        for (const auto& n : seen_) msg << " " << n;
        throw Error(msg.str());
      }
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
                ", got '" + text + "'");
  }

  const ParamMap& values_;
  std::string_view section_;
  std::vector<std::string> seen_;
};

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
  if (!ok) throw Error(std::string(field) + " must be " + std::string(rule) + ", got " + format_double(value));
}

}  // namespace tmtrack
