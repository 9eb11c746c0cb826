# The GStreamer plugin libgsttmtrack.so with the element `tmtrack` (docs/gstreamer.md). Built when the GStreamer 1.22
# development packages are present (make deps installs them); the element's code is a static library so that tests
# register the element into their own process (GstHarness) and the shared object stays a thin wrapper.
add_library(tmtrack_gst_element STATIC gsttmtrack.cpp stream_tracker.cpp)
target_include_directories(tmtrack_gst_element PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tmtrack_gst_element PUBLIC tmtrack PkgConfig::GST PRIVATE tmtrack_warnings)
set_target_properties(tmtrack_gst_element PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(gsttmtrack MODULE plugin.cpp)
target_link_libraries(gsttmtrack PRIVATE tmtrack_gst_element tmtrack_warnings)
target_compile_definitions(gsttmtrack PRIVATE TMTRACK_GST_VERSION="${PROJECT_VERSION}")
# In build/gst/: GST_PLUGIN_PATH=build/gst gst-inspect-1.0 tmtrack
set_target_properties(gsttmtrack PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
install(TARGETS gsttmtrack LIBRARY DESTINATION lib/${CMAKE_LIBRARY_ARCHITECTURE}/gstreamer-1.0)

# tmtrack beside cvtracker (scripts/gst-peers.sh, docs/gstreamer.md).
add_executable(tmtrack_gst_peers tools/gst_peers.cpp)
target_link_libraries(tmtrack_gst_peers PRIVATE tmtrack_gst_element nlohmann_json::nlohmann_json tmtrack_warnings)
