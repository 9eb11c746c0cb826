// Tracks one target through a video with tmtrack and prints one box per frame.
// Usage: track_video VIDEO X Y W H [TRACKER]   (the box in the first frame, 0-based pixels; tracker default rtm)
#include <cstdio>
#include <opencv2/videoio.hpp>
#include <string>
#include <tmtrack/track/tracker.hpp>

int main(int argc, char** argv) {
  if (argc < 6) return std::fprintf(stderr, "usage: %s VIDEO X Y W H [TRACKER]\n", argv[0]), 2;
  cv::VideoCapture video(argv[1]);
  cv::Mat frame;
  if (!video.read(frame)) return std::fprintf(stderr, "cannot read %s\n", argv[1]), 1;
  auto tracker = tmtrack::create_tracker(argc > 6 ? argv[6] : "rtm");
  tracker->init(frame, {std::stod(argv[2]), std::stod(argv[3]), std::stod(argv[4]), std::stod(argv[5])});
  for (int i = 2; video.read(frame); ++i) {
    const tmtrack::TrackResult r = tracker->update(frame);
    if (r.box) {
      std::printf("%d %s %.2f,%.2f,%.2f,%.2f score %.3f\n", i, std::string(to_string(r.status)).c_str(), r.box->x,
                  r.box->y, r.box->width, r.box->height, r.score);
    } else {
      std::printf("%d %s\n", i, std::string(to_string(r.status)).c_str());
    }
  }
}
