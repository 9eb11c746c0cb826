// OpenCV 4.6's TLD crashes (an empty scan grid) or never returns (no negative window) from init on some boxes, and
// runs for minutes per frame on boxes that are a tiny part of the frame; tmtrack's `tld` refuses those boxes with an
// Error (src/track/opencv_trackers.cpp). On random frames and boxes, each in a child process with a CPU-time limit
// (RLIMIT_CPU: the load of a shared machine does not change the verdict) and a wall-clock backstop: tmtrack's `tld`
// never crashes or hangs on init and two updates, and every box it refuses makes OpenCV's own TLD crash, hang, or
// take more than 5 CPU seconds for init and one update (the check refuses nothing OpenCV tracks at a usable speed).
// Label `soak`: a hang costs the time limit.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/tracking/tracking_legacy.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

enum class Outcome { returned, refused, crashed, hung };

// CPU seconds. TLD's init and update on these frames take well under a second unless the box is a tiny part of the
// frame; just under the refusal bound (1/20000 of the frame) they take up to 12 s per frame, and every box measured
// above it took more than 5 s for init and one update, most over 20 s (docs/opencv-trackers.md). tmtrack's tld gets
// the time of init and two slow updates; OpenCV's, on a refused box, must crash or not be done within 5 s.
constexpr rlim_t kOursCpuLimitSeconds = 40;
constexpr rlim_t kTheirsCpuLimitSeconds = 5;
constexpr unsigned kWallLimitSeconds = 900;  // a backstop for a hang that does not use the CPU
constexpr int kRefused = 10;

/// Runs `body` in a child process: `returned` when it exits 0, `refused` when it exits kRefused, `hung` when it used
/// more than `cpu_seconds` of CPU or is still running after kWallLimitSeconds, `crashed` on any other end.
template <class Body>
Outcome in_child(rlim_t cpu_seconds, Body body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit cpu{cpu_seconds, cpu_seconds + 5};
    setrlimit(RLIMIT_CPU, &cpu);
    alarm(kWallLimitSeconds);
    _exit(body());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) {
    if (WEXITSTATUS(status) == 0) return Outcome::returned;
    if (WEXITSTATUS(status) == kRefused) return Outcome::refused;
    return Outcome::crashed;
  }
  return WIFSIGNALED(status) && (WTERMSIG(status) == SIGALRM || WTERMSIG(status) == SIGXCPU) ? Outcome::hung
                                                                                                : Outcome::crashed;
}

TEST(TldSoak, RefusesExactlyTheBoxesOpenCvCrashesOrHangsOn) {
  cv::RNG rng(20261222);
  int refused = 0, accepted = 0;
  for (int k = 0; k < 200; ++k) {
    const int w = rng.uniform(8, 200), h = rng.uniform(8, 160);
    const double bw = rng.uniform(1.0, static_cast<double>(w)), bh = rng.uniform(1.0, static_cast<double>(h));
    const Box box{rng.uniform(0.0, w - bw), rng.uniform(0.0, h - bh), bw, bh};
    cv::Mat frame(h, w, CV_8UC3);
    cv::RNG(k).fill(frame, cv::RNG::UNIFORM, 0, 256);
    const Outcome ours = in_child(kOursCpuLimitSeconds, [&] {
      auto tld = create_tracker("tld");
      try {
        tld->init(frame, box);
      } catch (const Error&) {
        return kRefused;
      }
      (void)tld->update(frame);
      (void)tld->update(frame);
      return 0;
    });
    const std::string what = std::to_string(bw) + "x" + std::to_string(bh) + " box at " + std::to_string(box.x) +
                             "," + std::to_string(box.y) + " in a " + std::to_string(w) + "x" + std::to_string(h) +
                             " frame";
    ASSERT_TRUE(ours == Outcome::returned || ours == Outcome::refused) << "tmtrack's tld crashed or hung on a " << what;
    if (ours == Outcome::returned) {
      ++accepted;
      continue;
    }
    ++refused;
    const Outcome theirs = in_child(kTheirsCpuLimitSeconds, [&] {
      auto tld = cv::legacy::TrackerTLD::create();
      try {
        tld->init(frame, box.to_rect2d());
      } catch (const cv::Exception&) {
        return 1;  // OpenCV refused it itself: tmtrack should have let OpenCV say so
      }
      cv::Rect2d out;
      (void)tld->update(frame, out);
      return 0;
    });
    EXPECT_TRUE(theirs == Outcome::crashed || theirs == Outcome::hung)
        << "tmtrack refused a " << what << " that OpenCV's TLD initialises and updates on within "
        << kTheirsCpuLimitSeconds << " CPU s";
  }
  // The draw holds both kinds, so both halves of the claim are exercised.
  EXPECT_GT(refused, 20);
  EXPECT_GT(accepted, 20);
}

}  // namespace
}  // namespace tmtrack
