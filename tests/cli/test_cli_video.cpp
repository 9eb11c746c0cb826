// `tmtrack track --video`: the annotated video is written at the source's frame rate, and `.mp4` in H.264 when the
// installed back end can encode it; the summary and the JSON say which codec was used.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli_runner.hpp"

namespace tmtrack::test {
namespace {
namespace fs = std::filesystem;

// A 10 fps video (as OpenCV's vtest.avi): 30 frames 160x120 of a bright square moving right on noise.
fs::path make_10fps_video(const fs::path& dir) {
  const fs::path path = dir / "ten.avi";
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, {160, 120}, true);
  for (int i = 0; i < 30; ++i) {
    cv::Mat frame(120, 160, CV_8UC3);
    cv::RNG(3).fill(frame, cv::RNG::UNIFORM, 0, 80);
    cv::rectangle(frame, cv::Rect(30 + 2 * i, 50, 20, 20), {200, 220, 240}, cv::FILLED);
    writer.write(frame);
  }
  return path;
}

std::string fourcc_of(const cv::VideoCapture& capture) {
  const auto code = static_cast<int>(capture.get(cv::CAP_PROP_FOURCC));
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((code >> (8 * i)) & 0xff);
  return s;
}

struct Written {
  nlohmann::json video;  ///< the JSON summary's "video" object
  std::string output;    ///< what the CLI printed
};

Written track_with_video(const std::string& source, const fs::path& video, const fs::path& dir,
                         const std::string& extra = "") {
  const CliResult r = run_cli("track " + source + " -t tm --box 30,50,20,20 -n 12 --json " +
                              (dir / "s.json").string() + " --video " + video.string() + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "s.json"));
  EXPECT_TRUE(j.contains("video")) << j.dump(2);
  return {j.value("video", nlohmann::json::object()), r.output};
}

TEST(CliVideo, WrittenAtTheFrameRateOfTheSource) {
  const fs::path dir = fresh_dir("video_fps");
  const fs::path source = make_10fps_video(dir);
  for (const char* name : {"out.avi", "out.mp4"}) {
    const Written w = track_with_video(source.string(), dir / name, dir);
    EXPECT_EQ(w.video["fps"], 10.0) << name;
    EXPECT_EQ(w.video["frames"], 12) << name;
    cv::VideoCapture capture((dir / name).string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(capture.isOpened()) << name;
    EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 10.0, 1e-6) << name;
  }
  // --video-fps overrides it; a synthetic scene has no frame rate and gets the documented 25 fps.
  EXPECT_EQ(track_with_video(source.string(), dir / "o.avi", dir, " --video-fps 5").video["fps"], 5.0);
  EXPECT_EQ(track_with_video("'synth:satellite?frames=12&size=160x120'", dir / "s.avi", dir).video["fps"], 25.0);
  fs::remove_all(dir);
}

TEST(CliVideo, Mp4IsH264WhereTheBackendHasItAndTheCodecIsNamed) {
  const fs::path dir = fresh_dir("video_codec");
  const fs::path source = make_10fps_video(dir);
  const Written avi = track_with_video(source.string(), dir / "out.avi", dir);
  EXPECT_EQ(avi.video["codec"], "MJPG");
  EXPECT_NE(avi.output.find("(Motion JPEG, MJPG, 10 fps, 12 frames)"), std::string::npos) << avi.output;

  // Whether this OpenCV/FFmpeg can encode H.264 at all: the codec tmtrack reports must be H.264 exactly then.
  bool h264_available = false;
  {
    cv::VideoWriter probe((dir / "probe.mp4").string(), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 10.0,
                          {160, 120}, true);
    h264_available = probe.isOpened();
  }
  const Written mp4 = track_with_video(source.string(), dir / "out.mp4", dir);
  const std::string codec = mp4.video["codec"];
  if (h264_available) {
    EXPECT_TRUE(codec == "avc1" || codec == "H264") << codec;
    EXPECT_EQ(mp4.video["codec_name"], "H.264");
  } else {
    EXPECT_EQ(codec, "mp4v");
    EXPECT_EQ(mp4.video["codec_name"], "MPEG-4 Part 2");
  }
  EXPECT_NE(mp4.output.find("(" + mp4.video["codec_name"].get<std::string>() + ", " + codec + ", 10 fps"),
            std::string::npos)
      << mp4.output;
  // The file holds what the JSON says.
  cv::VideoCapture capture((dir / "out.mp4").string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened());
  const std::string read = fourcc_of(capture);
  if (h264_available) {
    EXPECT_TRUE(read == "avc1" || read == "h264" || read == "H264") << read;
  } else {
    EXPECT_EQ(read, "mp4v");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack::test
