#pragma once
/// @file
/// The one exception type of tmtrack. Contract violations (a bad argument, an unreadable file, an invalid
/// parameter) throw `tmtrack::Error`; expected events while tracking (lost, occluded, low confidence) are part of the
/// returned `TrackResult` instead.

#include <stdexcept>
#include <string>

namespace tmtrack {

/// Thrown for contract violations. The message names what is wrong, where (path, line, field) and what to do.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tmtrack
