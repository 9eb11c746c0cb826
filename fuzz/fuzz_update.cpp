// Fuzzes init()/update() of tmtrack's own trackers on random frames and boxes: sizes, channel counts, boxes on or
// past the border, frames that change size. Only tmtrack::Error may escape (for a rejected initial box).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/track/tracker.hpp"

namespace {

/// Reads bytes from the fuzzer input, zeros when it runs out.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t next() { return pos_ < size_ ? data_[pos_++] : 0; }
  int in(int lo, int hi) { return lo + next() % (hi - lo + 1); }
  cv::Mat frame(int w, int h, int channels) {
    cv::Mat m(h, w, channels == 3 ? CV_8UC3 : CV_8UC1);
    const std::uint64_t seed = (static_cast<std::uint64_t>(next()) << 8) | next();
    cv::RNG rng(seed + 1);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  std::vector<std::string> names;
  for (const auto& t : tmtrack::available_trackers()) {
    if (t.name == "tm" || t.name == "dtm" || t.name == "rtm") names.emplace_back(t.name);
  }
  const std::string& name = names[in.next() % names.size()];
  int w = in.in(8, 160), h = in.in(8, 120);
  const int channels = in.next() % 2 ? 3 : 1;
  const tmtrack::Box box{in.in(-20, 170) + in.next() / 256.0, in.in(-20, 130) + in.next() / 256.0,
                         static_cast<double>(in.in(-2, 80)), static_cast<double>(in.in(-2, 80))};
  auto tracker = tmtrack::create_tracker(name);
  try {
    tracker->init(in.frame(w, h, channels), box);
  } catch (const tmtrack::Error&) {
    return 0;  // rejected initial box: the documented contract
  }
  const int updates = in.in(1, 6);
  for (int k = 0; k < updates; ++k) {
    if (in.next() % 8 == 0) {  // the stream changes size
      w = in.in(8, 160);
      h = in.in(8, 120);
    }
    const tmtrack::TrackResult r = tracker->update(in.frame(w, h, in.next() % 4 ? channels : 4 - channels));
    if (r.box && !r.box->valid()) __builtin_trap();
  }
  return 0;
}
