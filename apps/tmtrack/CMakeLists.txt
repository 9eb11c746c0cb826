file(GLOB TMTRACK_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(tmtrack_cli ${TMTRACK_CLI_SOURCES})
set_target_properties(tmtrack_cli PROPERTIES OUTPUT_NAME tmtrack)
# highgui for `track --show` (live_view.cpp) only: the library has no window.
find_package(OpenCV 4.6 REQUIRED COMPONENTS highgui)
target_link_libraries(tmtrack_cli PRIVATE tmtrack opencv_highgui nlohmann_json::nlohmann_json CLI11::CLI11
                                          spdlog::spdlog tmtrack_warnings)
install(TARGETS tmtrack_cli RUNTIME DESTINATION bin)
