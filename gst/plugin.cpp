// The shared object GStreamer loads (libgsttmtrack.so): one element, `tmtrack`.
#include "gsttmtrack.hpp"

#define PACKAGE "tmtrack"

// TMTRACK_GST_VERSION is the project's version (CMake project(VERSION)); the repository has no licence file, hence
// GStreamer's "unknown" licence.
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, tmtrack,
                  "Template-matching trackers of tmtrack (dtm, rtm) and OpenCV's peers in a pipeline",
                  gst_tmtrack_plugin_init, TMTRACK_GST_VERSION, "unknown", "tmtrack", "tmtrack")
