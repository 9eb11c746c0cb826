// Built into tmtrack_tests when CMake found no GStreamer 1.22 development packages: says so instead of passing.
#include <gtest/gtest.h>

TEST(GstElement, NeedsGStreamer) {
  GTEST_SKIP() << "GStreamer 1.22 development packages are absent, so the element tmtrack (gst/) and its tests were "
                  "not built; run make deps (libgstreamer1.0-dev, libgstreamer-plugins-base1.0-dev) and make build";
}
