# libFuzzer targets, built only with -DABSORBER_FUZZ=ON and clang (./setup.sh fuzz): the
# library is instrumented (fuzzer-no-link, ASan, UBSan) by the top-level CMakeLists.txt.
foreach(t fuzz_scenario fuzz_bounds fuzz_report fuzz_checkpoint)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE absorber_internal)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
