cmake_minimum_required(VERSION 3.25)
project(tmtrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TMTRACK_WERROR "Treat compiler warnings as errors" OFF)
option(TMTRACK_BUILD_TESTS "Build the tests" ON)
option(TMTRACK_BUILD_BENCH "Build the benchmarks" ON)
option(TMTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TMTRACK_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
# The GStreamer element `tmtrack` (gst/): AUTO builds it when pkg-config finds GStreamer 1.22's development packages
# (make deps installs them), ON requires them, OFF skips it.
set(TMTRACK_BUILD_GST AUTO CACHE STRING "Build the GStreamer plugin in gst/ (AUTO, ON or OFF)")
set_property(CACHE TMTRACK_BUILD_GST PROPERTY STRINGS AUTO ON OFF)
# Off by default in sanitizer and fuzzing builds: an instrumented module loads only into an interpreter started with
# the sanitizer runtime preloaded.
if(TMTRACK_SANITIZE OR TMTRACK_FUZZ)
  set(TMTRACK_PYTHON_DEFAULT OFF)
else()
  set(TMTRACK_PYTHON_DEFAULT ON)
endif()
option(TMTRACK_BUILD_PYTHON "Build the Python module tmtrack (pybind11, for /usr/bin/python3)" ${TMTRACK_PYTHON_DEFAULT})

if(TMTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio video tracking calib3d)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg-turbo: image frames decoded with their damage reported (src/io/jpeg.cpp)

set(TMTRACK_HAVE_GST OFF)
if(NOT TMTRACK_BUILD_GST STREQUAL "OFF")
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(GST IMPORTED_TARGET gstreamer-1.0>=1.22 gstreamer-base-1.0>=1.22 gstreamer-video-1.0>=1.22)
    pkg_check_modules(GST_CHECK IMPORTED_TARGET gstreamer-check-1.0>=1.22)
  endif()
  if(GST_FOUND)
    set(TMTRACK_HAVE_GST ON)
  elseif(TMTRACK_BUILD_GST STREQUAL "ON")
    message(FATAL_ERROR "TMTRACK_BUILD_GST=ON but GStreamer 1.22 was not found: run make deps (libgstreamer1.0-dev, "
                        "libgstreamer-plugins-base1.0-dev)")
  else()
    message(STATUS "GStreamer 1.22 development packages not found: the element tmtrack (gst/) is not built")
  endif()
endif()

add_library(tmtrack_warnings INTERFACE)
target_compile_options(tmtrack_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                                  -Wno-missing-field-initializers
                                                  $<$<BOOL:${TMTRACK_WERROR}>:-Werror>)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(tmtrack_warnings INTERFACE -Wno-restrict)
endif()

# include/tmtrack/version.hpp, generated in the build tree from project(VERSION).
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/tmtrack/version.hpp @ONLY)

# The library: every source under src/, grouped by concern (core, io, match, predict, track, sim, eval, ...).
file(GLOB_RECURSE TMTRACK_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(tmtrack ${TMTRACK_SOURCES})
add_library(tmtrack::tmtrack ALIAS tmtrack)
target_include_directories(tmtrack PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                          $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include> $<INSTALL_INTERFACE:include>
                                   PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tmtrack PUBLIC ${OpenCV_LIBS} PRIVATE yaml-cpp nlohmann_json::nlohmann_json JPEG::JPEG
                                                            $<BUILD_INTERFACE:tmtrack_warnings>)
target_compile_options(tmtrack PRIVATE $<$<CONFIG:Release>:-O3>)
# Position-independent when the Python module (a shared object) links the static library.
if(TMTRACK_BUILD_PYTHON OR TMTRACK_HAVE_GST)  # or the GStreamer plugin
  set_target_properties(tmtrack PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

add_subdirectory(apps/tmtrack)
if(TMTRACK_HAVE_GST)
  add_subdirectory(gst)
endif()
if(TMTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TMTRACK_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(TMTRACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TMTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()

install(TARGETS tmtrack EXPORT tmtrackTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY include/tmtrack DESTINATION include)
install(FILES ${PROJECT_BINARY_DIR}/include/tmtrack/version.hpp DESTINATION include/tmtrack)
install(EXPORT tmtrackTargets NAMESPACE tmtrack:: DESTINATION lib/cmake/tmtrack)

# The package: find_package(tmtrack CONFIG) (its Config file finds OpenCV, yaml-cpp, nlohmann_json and JPEG), and
# pkg-config's tmtrack.pc.
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tmtrackConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/tmtrackConfig.cmake INSTALL_DESTINATION lib/cmake/tmtrack)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tmtrackConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tmtrackConfig.cmake ${PROJECT_BINARY_DIR}/tmtrackConfigVersion.cmake
        DESTINATION lib/cmake/tmtrack)
set(TMTRACK_PC_SYSTEM_INCLUDES "")
foreach(dir IN LISTS OpenCV_INCLUDE_DIRS)
  string(APPEND TMTRACK_PC_SYSTEM_INCLUDES " -isystem ${dir}")
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/cmake/tmtrack.pc.in ${PROJECT_BINARY_DIR}/tmtrack.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/tmtrack.pc DESTINATION lib/pkgconfig)

# The installed package used from outside: examples/cpp built with find_package(tmtrack) and pkg-config, and
# examples/python, on the same video (tests/package/consumer.sh).
if(TMTRACK_BUILD_TESTS AND TMTRACK_BUILD_PYTHON)
  add_test(NAME PackageExamples COMMAND bash ${PROJECT_SOURCE_DIR}/tests/package/consumer.sh ${PROJECT_BINARY_DIR}
                                        ${PROJECT_SOURCE_DIR} ${Python_EXECUTABLE})
  set_tests_properties(PackageExamples PROPERTIES TIMEOUT 600)
endif()
