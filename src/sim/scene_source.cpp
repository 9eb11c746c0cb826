#include "tmtrack/sim/scene_source.hpp"

#include <charconv>
#include <chrono>

#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

class SceneSource final : public FrameSource {
 public:
  explicit SceneSource(std::shared_ptr<const Scene> scene) : scene_(std::move(scene)) {}

  std::optional<Frame> next() override {
    if (next_ >= static_cast<std::size_t>(scene_->options().frames)) return std::nullopt;
    Frame f;
    f.index = next_;
    f.name = "frame " + std::to_string(next_ + 1);
    const auto start = std::chrono::steady_clock::now();
    f.image = scene_->render(static_cast<int>(next_) + 1);
    f.decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ++next_;
    return f;
  }
  std::optional<std::size_t> frame_count() const override {
    return static_cast<std::size_t>(scene_->options().frames);
  }

 private:
  std::shared_ptr<const Scene> scene_;
  std::size_t next_ = 0;
};

long long parse_integer(std::string_view key, std::string_view text) {
  long long v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc{} || end != text.data() + text.size()) {
    throw Error("synth source: " + std::string(key) + " must be an integer, got '" + std::string(text) + "'");
  }
  return v;
}

}  // namespace

bool is_scene_spec(std::string_view source) { return source.rfind("synth:", 0) == 0; }

Sequence scene_sequence(std::unique_ptr<Scene> scene) {
  std::shared_ptr<const Scene> shared(std::move(scene));
  Sequence seq;
  seq.name = std::string(to_string(shared->kind()));
  seq.kind = SourceKind::synthetic;
  const int frames = shared->options().frames;
  seq.groundtruth.reserve(static_cast<std::size_t>(frames));
  for (int f = 1; f <= frames; ++f) seq.groundtruth.push_back(shared->truth(f).box);
  seq.frames = std::make_unique<SceneSource>(shared);
  return seq;
}

Sequence open_scene_spec(std::string_view source) {
  if (!is_scene_spec(source)) throw Error("'" + std::string(source) + "' is not a synth:SCENE source");
  std::string_view rest = source.substr(6);
  const std::size_t q = rest.find('?');
  const SceneKind kind = parse_scene_kind(rest.substr(0, q));
  SceneOptions options;
  ParamMap overrides;
  std::string_view query = q == std::string_view::npos ? std::string_view{} : rest.substr(q + 1);
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const std::size_t eq = pair.find('=');
    if (eq == std::string_view::npos) {
      throw Error("synth source: '" + std::string(pair) + "' must be key=value (e.g. frames=500)");
    }
    const std::string_view key = pair.substr(0, eq), value = pair.substr(eq + 1);
    if (key == "frames") {
      const long long n = parse_integer(key, value);
      if (n < 1 || n > 100'000'000) throw Error("synth source: frames must be in [1, 100000000], got " + std::string(value));
      options.frames = static_cast<int>(n);
    } else if (key == "seed") {
      const long long s = parse_integer(key, value);
      if (s < 0) throw Error("synth source: seed must be >= 0, got " + std::string(value));
      options.seed = static_cast<std::uint64_t>(s);
    } else if (key == "size") {
      const std::size_t x = value.find('x');
      if (x == std::string_view::npos) throw Error("synth source: size must be WIDTHxHEIGHT, got " + std::string(value));
      options.size = {static_cast<int>(parse_integer("size width", value.substr(0, x))),
                      static_cast<int>(parse_integer("size height", value.substr(x + 1)))};
    } else if (key == "condition") {
      options.condition = parse_scene_condition(value);
    } else {
      overrides[std::string(key)] = std::string(value);
    }
  }
  options.validate();
  return scene_sequence(make_scene(kind, options, overrides));
}

}  // namespace tmtrack
