#pragma once
/// @file
/// The one exception type of tmtrack. Contract violations (a bad argument, an unreadable file, an invalid
/// parameter) throw `tmtrack::Error`; expected events while tracking (lost, occluded, low confidence) are part of the
/// returned `TrackResult` instead.

#include <stdexcept>
#include <string>

namespace tmtrack {

/// What kind of contract violation an `Error` reports, for callers that map errors onto their own (the Python
/// module: `invalid_value` → ValueError, `unknown_name` → KeyError, `other` → RuntimeError).
enum class ErrorKind {
  other,          ///< an unreadable file, a call out of order, a failed back end, ...
  invalid_value,  ///< a value outside its rule: a parameter, a box, a frame's type or size
  unknown_name,   ///< a name that is not known: a tracker, a parameter field, a section, a scene
};

/// Thrown for contract violations. The message names what is wrong, where (path, line, field) and what to do.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what, ErrorKind kind = ErrorKind::other) : std::runtime_error(what), kind_(kind) {}
  explicit Error(const char* what, ErrorKind kind = ErrorKind::other) : std::runtime_error(what), kind_(kind) {}

  [[nodiscard]] ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace tmtrack
