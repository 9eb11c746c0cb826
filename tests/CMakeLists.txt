find_package(GTest REQUIRED)
include(GoogleTest)

# Unit and synthetic tests: one executable; each TEST is registered with CTest on its own.
file(GLOB_RECURSE TMTRACK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/synthetic/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/dataset/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(NOT TMTRACK_HAVE_GST)
  list(APPEND TMTRACK_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gst/test_gst_absent.cpp)
endif()
add_executable(tmtrack_tests ${TMTRACK_TEST_SOURCES})
add_dependencies(tmtrack_tests tmtrack_cli)  # tests/cli/ runs the real CLI
target_link_libraries(tmtrack_tests PRIVATE tmtrack GTest::gtest_main nlohmann_json::nlohmann_json tmtrack_warnings)
target_include_directories(tmtrack_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)  # src/: internal headers
target_compile_definitions(tmtrack_tests PRIVATE TMTRACK_DATASETS_DIR="${PROJECT_SOURCE_DIR}/../shared/datasets"
                                                 TMTRACK_CLI="$<TARGET_FILE:tmtrack_cli>")
gtest_discover_tests(tmtrack_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Soak runs (hours of frames, minutes of wall time however loaded the machine): their own executable and the CTest
# label `soak`, which `make test` excludes; `make soak` runs them alone, with an hour per test.
add_executable(tmtrack_soak_tests ${CMAKE_CURRENT_SOURCE_DIR}/soak/test_cli_soak.cpp
                                  ${CMAKE_CURRENT_SOURCE_DIR}/soak/test_tld_boxes.cpp)
add_dependencies(tmtrack_soak_tests tmtrack_cli)
target_link_libraries(tmtrack_soak_tests PRIVATE tmtrack GTest::gtest_main nlohmann_json::nlohmann_json tmtrack_warnings)
target_include_directories(tmtrack_soak_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tmtrack_soak_tests PRIVATE TMTRACK_CLI="$<TARGET_FILE:tmtrack_cli>")
gtest_discover_tests(tmtrack_soak_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 3600 LABELS soak)

if(TMTRACK_HAVE_GST)
  add_subdirectory(gst)
endif()
