find_package(benchmark REQUIRED)
foreach(b bench_simulate bench_optimize bench_ensemble)
  add_executable(${b} ${b}.cpp)
  target_link_libraries(${b} PRIVATE absorber_internal benchmark::benchmark)
  target_compile_definitions(${b} PRIVATE ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The checkpoint's size and write time against the evaluations it holds (no Google Benchmark:
# one table).
add_executable(bench_checkpoint bench_checkpoint.cpp)
target_link_libraries(bench_checkpoint PRIVATE absorber_internal)
# Two threads' counters in one cache line against 64 bytes apart (no Google Benchmark: one table).
add_executable(bench_shared_counters bench_shared_counters.cpp)
target_link_libraries(bench_shared_counters PRIVATE absorber_internal)
# A real run's checkpoints written both ways: the whole file each iteration, and snapshot + journal.
add_executable(bench_checkpoint_run bench_checkpoint_run.cpp)
target_link_libraries(bench_checkpoint_run PRIVATE absorber_internal)

# The heaviest common headers (the library's, ABSORBER_PCH) parsed once for every benchmark
# instead of once a program: one precompiled header, reused by the programs with the same flags.
if(ABSORBER_PCH)
  target_precompile_headers(bench_simulate PRIVATE <nlohmann/json.hpp> <Eigen/Dense> <algorithm> <cmath> <functional>
                            <map> <memory> <optional> <sstream> <string> <vector>)
  # The same definitions as the header was compiled with (GCC takes it only then).
  foreach(b bench_optimize bench_ensemble bench_checkpoint bench_shared_counters bench_checkpoint_run)
    target_precompile_headers(${b} REUSE_FROM bench_simulate)
    target_compile_definitions(${b} PRIVATE ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endif()

# A peer: pagmo2's pso_gen on the same objective (Debian libpagmo-dev, in setup.sh).
find_package(Pagmo QUIET)
if(Pagmo_FOUND)
  add_executable(bench_pagmo bench_pagmo.cpp)
  target_link_libraries(bench_pagmo PRIVATE absorber_internal Pagmo::pagmo)
  target_compile_definitions(bench_pagmo PRIVATE ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # A peer: pagmo2's nsga2 and nspso on the two-objective problem of bounds/wide.json.
  add_executable(bench_mopso_pagmo bench_mopso_pagmo.cpp)
  target_link_libraries(bench_mopso_pagmo PRIVATE absorber_internal Pagmo::pagmo)
  target_compile_definitions(bench_mopso_pagmo PRIVATE ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The engine's problem suite (ZDT1-4, 6, DTLZ2) beside nsga2 and nspso: where engine changes are chosen.
  add_executable(bench_mopso_suite bench_mopso_suite.cpp)
  target_link_libraries(bench_mopso_suite PRIVATE absorber_internal Pagmo::pagmo)
  # Runtime distributions (COCO / BBOB method): evaluations to a target over many runs, ours beside
  # pagmo's pso_gen, sade, cmaes and NLopt's CRS2.
  add_executable(bench_runtime_distribution bench_runtime_distribution.cpp)
  target_link_libraries(bench_runtime_distribution PRIVATE absorber_internal Pagmo::pagmo NLopt::nlopt OpenMP::OpenMP_CXX)
  target_compile_definitions(bench_runtime_distribution PRIVATE ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ABSORBER_PCH)  # not bench_runtime_distribution: OpenMP's flags change what Eigen's headers compile to
    foreach(b bench_pagmo bench_mopso_pagmo bench_mopso_suite)
      target_precompile_headers(${b} REUSE_FROM bench_simulate)
      target_compile_definitions(${b} PRIVATE ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endforeach()
  endif()
else()
  message(STATUS "pagmo2 not found: bench_pagmo is not built (apt-get install libpagmo-dev)")
endif()

# The ensemble's SIMD type by measurement: std::experimental::simd against xsimd (Debian
# libxsimd-dev) and Highway (libhwy-dev), header-only, installed by setup.sh's bench extras. One
# source compiled once per instruction set (BENCH_SIMD_PART), each with the kernel's
# -ffp-contract=off; Highway's static AVX2 / AVX3 targets need more flags than the library's.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp)
find_path(HWY_INCLUDE_DIR hwy/highway.h)
if(XSIMD_INCLUDE_DIR)
  set(simd_parts 4 8)
  set(simd_flags_4 -mavx2)
  set(simd_flags_8 -mavx512f)
  if(HWY_INCLUDE_DIR)
    list(APPEND simd_parts 41 81)
    set(simd_flags_41 -mavx2 -mfma -mbmi -mbmi2 -mf16c -mpclmul -maes)
    set(simd_flags_81 ${simd_flags_41} -mavx512f -mavx512vl -mavx512dq -mavx512bw)
  else()
    message(STATUS "Highway not found: bench_simd_types measures xsimd only (apt-get install libhwy-dev)")
  endif()
  add_executable(bench_simd_types bench_simd_types.cpp)
  foreach(id ${simd_parts})
    add_library(bench_simd_types_${id} OBJECT bench_simd_types.cpp)
    target_link_libraries(bench_simd_types_${id} PRIVATE absorber_internal)
    target_include_directories(bench_simd_types_${id} PRIVATE ${XSIMD_INCLUDE_DIR})
    target_compile_definitions(bench_simd_types_${id} PRIVATE BENCH_SIMD_PART=${id})
    target_compile_options(bench_simd_types_${id} PRIVATE -ffp-contract=off ${simd_flags_${id}})
    target_sources(bench_simd_types PRIVATE $<TARGET_OBJECTS:bench_simd_types_${id}>)
  endforeach()
  target_link_libraries(bench_simd_types PRIVATE absorber_internal)
  target_compile_definitions(bench_simd_types PRIVATE BENCH_SIMD_PART=0 ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             $<$<BOOL:${HWY_INCLUDE_DIR}>:BENCH_SIMD_HAVE_HWY>)
  target_compile_options(bench_simd_types PRIVATE -ffp-contract=off)
else()
  message(STATUS "xsimd not found: bench_simd_types is not built (apt-get install libxsimd-dev libhwy-dev)")
endif()

# CI runs each benchmark program once at a tiny size: they still build and run (no timing asserted).
if(ABSORBER_BUILD_TESTS)
  add_test(NAME Bench.Smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_all.sh ${PROJECT_BINARY_DIR} --quick)
  set_tests_properties(Bench.Smoke PROPERTIES TIMEOUT 300 COST 37)  # COST: started early (tests/CMakeLists.txt)
endif()
