# Tests of the GStreamer element (gst/) and of the CLI's live sources; built when GStreamer is (TMTRACK_HAVE_GST).
# The element is registered statically into the test process (GstHarness from gstreamer-check-1.0), so sanitizer
# builds test the instrumented code.
add_executable(tmtrack_gst_tests test_gst_element.cpp test_gst_cli.cpp)
add_dependencies(tmtrack_gst_tests tmtrack_cli)
target_link_libraries(tmtrack_gst_tests PRIVATE tmtrack_gst_element PkgConfig::GST_CHECK GTest::gtest_main
                                                nlohmann_json::nlohmann_json tmtrack_warnings)
target_include_directories(tmtrack_gst_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(tmtrack_gst_tests PRIVATE TMTRACK_DATASETS_DIR="${PROJECT_SOURCE_DIR}/../shared/datasets"
                                                     TMTRACK_CLI="$<TARGET_FILE:tmtrack_cli>")
gtest_discover_tests(tmtrack_gst_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The live view under Xvfb (skipped, exit 77, where Xvfb, xdotool or ffmpeg is missing).
add_test(NAME GstCli.ShowUnderXvfb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_show_xvfb.sh
                                           $<TARGET_FILE:tmtrack_cli> ${PROJECT_SOURCE_DIR}/../shared/datasets)
set_tests_properties(GstCli.ShowUnderXvfb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
