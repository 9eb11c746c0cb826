// Tracks one target through a video with tmtrack and prints one box per frame.
// Usage: track_video VIDEO X Y W H [TRACKER]   (the box in the first frame, 0-based pixels; tracker default rtm)
#include <cstdio>
#include <exception>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>
#include <tmtrack/track/tracker.hpp>

// The number `text`, or an error naming the argument.
double number(const char* text, const char* name) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || text[used] != '\0') {
    throw std::invalid_argument(std::string(name) + " must be a number, got '" + text + "'");
  }
  return value;
}

int main(int argc, char** argv) {
  if (argc < 6) return std::fprintf(stderr, "usage: %s VIDEO X Y W H [TRACKER]\n", argv[0]), 2;
  try {
    const tmtrack::Box box{number(argv[2], "X"), number(argv[3], "Y"), number(argv[4], "W"), number(argv[5], "H")};
    cv::VideoCapture video(argv[1]);
    cv::Mat frame;
    if (!video.read(frame)) return std::fprintf(stderr, "%s: cannot read the video %s\n", argv[0], argv[1]), 1;
    auto tracker = tmtrack::create_tracker(argc > 6 ? argv[6] : "rtm");
    tracker->init(frame, box);
    for (int i = 2; video.read(frame); ++i) {
      const tmtrack::TrackResult r = tracker->update(frame);
      if (r.box) {
        std::printf("%d %s %.2f,%.2f,%.2f,%.2f score %.3f\n", i, std::string(to_string(r.status)).c_str(), r.box->x,
                    r.box->y, r.box->width, r.box->height, r.score);
      } else {
        std::printf("%d %s\n", i, std::string(to_string(r.status)).c_str());
      }
    }
  } catch (const std::exception& e) {  // tmtrack::Error (a bad box, an unknown tracker) and bad numbers
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
