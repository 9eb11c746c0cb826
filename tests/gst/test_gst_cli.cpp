// `tmtrack track` on live sources through OpenCV's GStreamer back end: a pipeline ending in appsink runs with the
// outputs of a file; an unreachable URL and a broken pipeline fail with a clear error and a non-zero exit.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace tmtrack::test {
namespace {

/// A TCP port on 127.0.0.1 where nothing listens: bound by the kernel's choice, then closed.
int closed_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    return 9;  // discard: nothing listens there on a test machine
  }
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

TEST(GstCli, PipelineEndingInAppsinkRuns) {
  const auto dir = fresh_dir("gst_pipeline");
  const auto json = dir / "summary.json";
  const auto results = dir / "results.txt";
  const CliResult r = run_cli("track \"videotestsrc num-buffers=300 pattern=ball ! video/x-raw,width=160,height=120 "
                              "! videoconvert ! appsink\" -t dtm --box 60,40,40,40 -o " + results.string() +
                              " --json " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("live stream, 300 frames"), std::string::npos) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(summary["frames"], 300);
  EXPECT_EQ(summary["interrupted"], false);
  EXPECT_EQ(lines_of(results).size(), 300u);
}

// `timeout 120` only catches a hang (exit 124); the URL's own failure takes a second.
TEST(GstCli, UnreachableRtspUrlFailsClearly) {
  const std::string url = "rtsp://127.0.0.1:" + std::to_string(closed_port()) + "/x";
  const CliResult r = run_cli("track " + url + " --box 1,1,10,10 -q");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("cannot open the stream '" + url + "'"), std::string::npos) << r.output;
  const CliResult hang = run_cli("--version >/dev/null; timeout 120 " + std::string(TMTRACK_CLI) + " track " + url +
                                 " --box 1,1,10,10 -q");
  EXPECT_NE(hang.exit_code, 124) << "the run hung";
  EXPECT_NE(hang.exit_code, 0);
}

TEST(GstCli, BrokenPipelinesFailClearly) {
  const CliResult missing = run_cli("track \"videotestsrc ! nosuchelement ! appsink\" --box 1,1,10,10 -q");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("cannot start the GStreamer pipeline"), std::string::npos) << missing.output;
  const CliResult no_appsink = run_cli("track \"videotestsrc ! fakesink\" --box 1,1,10,10 -q");
  EXPECT_NE(no_appsink.exit_code, 0);
  EXPECT_NE(no_appsink.output.find("does not end in appsink"), std::string::npos) << no_appsink.output;
}

}  // namespace
}  // namespace tmtrack::test
