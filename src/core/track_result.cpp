#include "tmtrack/core/track_result.hpp"

namespace tmtrack {

std::string_view to_string(Status status) {
  switch (status) {
    case Status::tracking: return "tracking";
    case Status::coasting: return "coasting";
    case Status::lost: return "lost";
    case Status::reacquired: return "reacquired";
  }
  return "unknown";
}

}  // namespace tmtrack
