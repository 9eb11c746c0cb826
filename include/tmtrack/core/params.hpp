#pragma once
/// @file
/// One mechanism for every algorithm's parameters.
///
/// Each algorithm has one plain `Params` struct with its defaults written in the header, a `validate()` that throws
/// `tmtrack::Error` naming field, value and rule, and a `visit(FieldVisitor&)` member that lists its fields by name,
/// each with its description (`FieldDoc`: meaning, unit, valid range). From that one list come: applying a
/// configuration file or `--set name=value` overrides (`apply_params`), the `params` object of the JSON summary
/// (`param_entries`), the CLI's `tmtrack trackers NAME` and `tmtrack params SECTION` listings, and the Python
/// module's `tmtrack.params(SECTION)`.

#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "tmtrack/core/error.hpp"

namespace tmtrack {

/// Names of the values of an enum used as a parameter, in the order of their underlying values 0, 1, 2, ...
/// Specialise next to each enum that appears in a `Params` struct.
template <class E>
std::span<const std::string_view> enum_names();

/// What a field means, for people: shown by `tmtrack trackers NAME`, `tmtrack params SECTION` and Python's
/// `tmtrack.params`. Every part may be empty; a field listed without one prints "(no description)".
struct FieldDoc {
  /// What the field does, and what 0 means where 0 switches something off. Full sentences.
  std::string_view meaning;
  /// Unit of the value ("px", "rad", "s", "m/s", "N", ...); empty for counts, ratios, flags and choices.
  std::string_view unit;
  /// The values `validate()` accepts, in its words ("in [0, 1]", "> 0", "0 (off) or >= 1"); empty: any value.
  std::string_view range;
};

/// Visits the fields of a `Params` struct by name. Implementations read or write the referenced values.
/// `visit` calls `v.field("name", member, {"meaning", "unit", "range"})`; the description may be left out.
class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  void field(std::string_view name, double& value, const FieldDoc& doc = {}) { on_field(name, value, doc); }
  void field(std::string_view name, int& value, const FieldDoc& doc = {}) { on_field(name, value, doc); }
  void field(std::string_view name, bool& value, const FieldDoc& doc = {}) { on_field(name, value, doc); }
  void field(std::string_view name, std::string& value, const FieldDoc& doc = {}) { on_field(name, value, doc); }
  /// An enumerated choice, as an index into `choices`.
  void choice(std::string_view name, int& index, std::span<const std::string_view> choices, const FieldDoc& doc = {}) {
    on_choice(name, index, choices, doc);
  }

  template <class E>
  requires std::is_enum_v<E>
  void field(std::string_view name, E& value, const FieldDoc& doc = {}) {
    int index = static_cast<int>(value);
    choice(name, index, enum_names<E>(), doc);
    value = static_cast<E>(index);
  }

 protected:
  virtual void on_field(std::string_view name, double& value, const FieldDoc& doc) = 0;
  virtual void on_field(std::string_view name, int& value, const FieldDoc& doc) = 0;
  virtual void on_field(std::string_view name, bool& value, const FieldDoc& doc) = 0;
  virtual void on_field(std::string_view name, std::string& value, const FieldDoc& doc) = 0;
  virtual void on_choice(std::string_view name, int& index, std::span<const std::string_view> choices,
                         const FieldDoc& doc) = 0;
};

/// Forwards every field to `inner` with `prefix` prepended to its name: a nested parameter struct listed under flat
/// names (`rtm`'s `kalman_q`, ...), its descriptions unchanged.
class PrefixedVisitor final : public FieldVisitor {
 public:
  PrefixedVisitor(FieldVisitor& inner, std::string_view prefix) : inner_(inner), prefix_(prefix) {}

 protected:
  void on_field(std::string_view name, double& value, const FieldDoc& doc) override {
    inner_.field(key(name), value, doc);
  }
  void on_field(std::string_view name, int& value, const FieldDoc& doc) override {
    inner_.field(key(name), value, doc);
  }
  void on_field(std::string_view name, bool& value, const FieldDoc& doc) override {
    inner_.field(key(name), value, doc);
  }
  void on_field(std::string_view name, std::string& value, const FieldDoc& doc) override {
    inner_.field(key(name), value, doc);
  }
  void on_choice(std::string_view name, int& index, std::span<const std::string_view> choices,
                 const FieldDoc& doc) override {
    inner_.choice(key(name), index, choices, doc);
  }

 private:
  [[nodiscard]] std::string key(std::string_view name) const { return prefix_ + std::string(name); }
  FieldVisitor& inner_;
  std::string prefix_;
};

/// Parameter values by field name, as text (from a config file section or `--set` options).
using ParamMap = std::map<std::string, std::string, std::less<>>;

/// One parameter as text, for reports. `kind` is "number", "integer", "bool" or "string" (enums are strings).
struct ParamEntry {
  std::string name;
  std::string value;
  std::string kind;
  /// The field's description (`FieldDoc`); `meaning` is empty when the field has none.
  std::string meaning;
  std::string unit;
  std::string range;
  /// The names an enumerated field accepts (empty for other kinds).
  std::vector<std::string> choices;
};

namespace detail {
std::vector<ParamEntry> collect_entries(const std::function<void(FieldVisitor&)>& visit);
void apply_map(const std::function<void(FieldVisitor&)>& visit, const ParamMap& values, std::string_view section);
}  // namespace detail

/// The fields of `params` as text entries, in declaration order.
template <class P>
std::vector<ParamEntry> param_entries(P params) {
  return detail::collect_entries([&](FieldVisitor& v) { params.visit(v); });
}

/// Sets the fields named in `values` (text parsed to each field's type). Throws `Error` naming `section.field` for
/// an unknown name (listing the known ones) or a value that does not parse. Does not validate: call `validate()`.
template <class P>
void apply_params(P& params, const ParamMap& values, std::string_view section) {
  detail::apply_map([&](FieldVisitor& v) { params.visit(v); }, values, section);
}

/// Throws `Error("<field> must be <rule>, got <value>")` unless `ok`. For `validate()` implementations.
void require(bool ok, std::string_view field, double value, std::string_view rule);

}  // namespace tmtrack
