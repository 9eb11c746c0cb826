# libFuzzer targets (clang only): configure with CXX=clang++ -DTMTRACK_FUZZ=ON -DTMTRACK_SANITIZE=ON.
# `make fuzz` builds them and runs each for FUZZ_SECONDS on its seed corpus in fuzz/corpus/<name>/.
foreach(target otb config update)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE tmtrack)
endforeach()
