# libFuzzer targets (clang only): configure with CXX=clang++ -DTMTRACK_FUZZ=ON -DTMTRACK_SANITIZE=ON (`make fuzz`
# does). The library is compiled with coverage instrumentation (fuzzer-no-link) so the fuzzer is guided by the
# parsers' and trackers' own branches, not just by the fuzz target's. `make fuzz` runs each target for FUZZ_SECONDS
# on its seed corpus in fuzz/corpus/<name>/.
target_compile_options(tmtrack PRIVATE -fsanitize=fuzzer-no-link)
foreach(target otb config update)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE tmtrack)
endforeach()
