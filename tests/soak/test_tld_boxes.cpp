// OpenCV 4.6's TLD crashes (an empty scan grid) or never returns (no negative window) from init on some boxes, and
// tmtrack's `tld` refuses those boxes with an Error (src/track/opencv_trackers.cpp). On random frames and boxes, each
// in a child process with a time limit: tmtrack's `tld` never crashes or hangs, and every box it refuses makes OpenCV's
// own TLD crash or hang (the check refuses nothing OpenCV could track). Label `soak`: a hang costs the time limit.
#include <gtest/gtest.h>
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

constexpr unsigned kLimitSeconds = 10;  // a TLD init on these frames takes well under a second when it returns
constexpr int kRefused = 10;

/// Runs `body` in a child process: `returned` when it exits 0, `refused` when it exits kRefused, `hung` when it is
/// still running after kLimitSeconds, `crashed` on any other end.
template <class Body>
Outcome in_child(Body body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    alarm(kLimitSeconds);
    _exit(body());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) {
    if (WEXITSTATUS(status) == 0) return Outcome::returned;
    if (WEXITSTATUS(status) == kRefused) return Outcome::refused;
    return Outcome::crashed;
  }
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM ? Outcome::hung : Outcome::crashed;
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
    const Outcome ours = in_child([&] {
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
    const Outcome theirs = in_child([&] {
      auto tld = cv::legacy::TrackerTLD::create();
      try {
        tld->init(frame, box.to_rect2d());
      } catch (const cv::Exception&) {
        return 1;  // OpenCV refused it itself: tmtrack should have let OpenCV say so
      }
      return 0;
    });
    EXPECT_TRUE(theirs == Outcome::crashed || theirs == Outcome::hung)
        << "tmtrack refused a " << what << " that OpenCV's TLD initialises on";
  }
  // The draw holds both kinds, so both halves of the claim are exercised.
  EXPECT_GT(refused, 20);
  EXPECT_GT(accepted, 20);
}

}  // namespace
}  // namespace tmtrack
