find_package(benchmark REQUIRED)
file(GLOB TMTRACK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(tmtrack_bench ${TMTRACK_BENCH_SOURCES})
target_link_libraries(tmtrack_bench PRIVATE tmtrack benchmark::benchmark_main tmtrack_warnings)
