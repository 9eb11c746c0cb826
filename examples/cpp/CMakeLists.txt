# A project outside tmtrack's tree that uses the installed package:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/where/tmtrack/is/installed
#   cmake --build build-example
cmake_minimum_required(VERSION 3.25)
project(track_video LANGUAGES CXX)
find_package(tmtrack 0.1 CONFIG REQUIRED)
add_executable(track_video track_video.cpp)
target_compile_features(track_video PRIVATE cxx_std_20)
target_link_libraries(track_video PRIVATE tmtrack::tmtrack)
