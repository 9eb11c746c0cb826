#!/usr/bin/env bash
# Installs the Debian 12 packages tmtrack needs to build, test and benchmark, when missing.
# Idempotent: does nothing (and needs no network) when everything is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  clang libclang-rt-14-dev              # libFuzzer targets (make fuzz) and the sanitizer runtimes
  libopencv-dev libopencv-contrib-dev   # images, video, peer trackers (OpenCV 4.6 + contrib)
  libjpeg62-turbo-dev                   # JPEG frames decoded with their damage reported (src/io/jpeg.cpp)
  libcli11-dev                          # command-line parsing
  nlohmann-json3-dev                    # JSON summaries
  libyaml-cpp-dev                       # configuration files
  libspdlog-dev libfmt-dev              # logging in the CLI
  libgtest-dev libgmock-dev             # tests
  libbenchmark-dev                      # benchmarks
  chromium                              # the HTML report test renders the page headless
  gnuplot-nox                           # plots (PNG via the pngcairo terminal)
  pybind11-dev python3-dev              # the Python module tmtrack (built for /usr/bin/python3)
  python3-numpy python3-pytest python3-opencv  # its tests, examples/python and bench/python_overhead.py
  python3-dask python3-distributed      # tmtrack eval --scheduler (dask-scheduler, dask-worker) and its test
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev  # the GStreamer element tmtrack (gst/; GstHarness from gstcheck)
  gstreamer1.0-tools                    # gst-launch-1.0, gst-inspect-1.0: the element's tests and docs/gstreamer.md
  gstreamer1.0-plugins-good gstreamer1.0-plugins-ugly  # qtmux/mp4mux, jpegenc, avimux; x264enc (the test videos)
  gstreamer1.0-libav                    # avdec_h264: decodebin decodes the test videos
  gstreamer1.0-opencv                   # cvtracker, the peer element of scripts/gst-peers.sh
  ffmpeg                                # ffprobe counts the frames of the element's recorded video
  xvfb xauth xdotool                    # a virtual display and a key press for the test of tmtrack track --show
)
if [[ "${TMTRACK_EXTRA_PACKAGES:-}" != "" ]]; then
  # shellcheck disable=SC2206
  packages+=(${TMTRACK_EXTRA_PACKAGES})
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
