#pragma once
/// @file
/// One mechanism for every algorithm's parameters.
///
/// Each algorithm has one plain `Params` struct with its defaults written in the header, a `validate()` that throws
/// `tmtrack::Error` naming field, value and rule, and a `visit(FieldVisitor&)` member that lists its fields by name.
/// From that one list come: applying a configuration file or `--set name=value` overrides (`apply_params`), the
/// `params` object of the JSON summary (`param_entries`), and the CLI's `tmtrack params NAME` listing.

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

/// Visits the fields of a `Params` struct by name. Implementations read or write the referenced values.
class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void field(std::string_view name, double& value) = 0;
  virtual void field(std::string_view name, int& value) = 0;
  virtual void field(std::string_view name, bool& value) = 0;
  virtual void field(std::string_view name, std::string& value) = 0;
  /// An enumerated choice, as an index into `choices`.
  virtual void choice(std::string_view name, int& index, std::span<const std::string_view> choices) = 0;

  template <class E>
    requires std::is_enum_v<E>
  void field(std::string_view name, E& value) {
    int index = static_cast<int>(value);
    choice(name, index, enum_names<E>());
    value = static_cast<E>(index);
  }
};

/// Parameter values by field name, as text (from a config file section or `--set` options).
using ParamMap = std::map<std::string, std::string, std::less<>>;

/// One parameter as text, for reports. `kind` is "number", "integer", "bool" or "string" (enums are strings).
struct ParamEntry {
  std::string name;
  std::string value;
  std::string kind;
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
