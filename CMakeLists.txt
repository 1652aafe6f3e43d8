cmake_minimum_required(VERSION 3.22)
project(absorber VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ABSORBER_BUILD_TESTS "Build the test suite" ON)
option(ABSORBER_BUILD_BENCH "Build the benchmarks" ON)
# ./setup.sh sanitize builds everything with AddressSanitizer + UndefinedBehaviorSanitizer
# (any report ends the process: no recovery), ./setup.sh fuzz the libFuzzer targets (clang).
option(ABSORBER_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(ABSORBER_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(ABSORBER_SANITIZE OR ABSORBER_FUZZ)
  # -O1 -g1: line numbers in the reports, and a build that fits CI's time on 2 cores.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ABSORBER_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Every dependency is a Debian package (see setup.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(NLopt REQUIRED)
find_package(CLI11 REQUIRED)

add_library(absorber
  # core: errors, JSON reading, atomic file writes, small numeric helpers (no physics)
  src/core/atomic_file.cpp
  # model: the scenario and what is derived from it once (data only)
  src/model/quadrature.cpp
  src/model/mode_shape.cpp
  src/model/scenario.cpp
  src/model/impact_size.cpp
  src/model/model.cpp
  src/model/coefficients.cpp
  src/model/motion.cpp
  src/model/absorber_family.cpp
  # model/families: one file per absorber family and their registry (docs/architecture.md)
  src/model/families/family.cpp
  src/model/families/rod_2to1.cpp
  src/model/families/tmd.cpp
  src/model/families/nes.cpp
  src/model/families/tmd_end_stops.cpp
  # dynamics: equations of motion, the impact, the integrator driver, the streamed metrics
  src/dynamics/impact.cpp
  src/dynamics/metrics.cpp
  src/dynamics/exact_model.cpp
  src/dynamics/exact_model_equations.cpp
  src/dynamics/floating_frame.cpp
  src/dynamics/simulate.cpp
  src/dynamics/integrator.cpp
  src/dynamics/butcher.cpp
  src/dynamics/small_nvector.cpp
  src/dynamics/kernel_run.cpp
  src/dynamics/run_batch.cpp
  src/dynamics/ensemble/ensemble.cpp
  src/dynamics/ensemble/lane_kernels_w1.cpp
  src/dynamics/ensemble/lane_kernels_w4.cpp
  src/dynamics/ensemble/lane_kernels_w8.cpp
  src/dynamics/ensemble/exact_lanes.cpp
  src/dynamics/ensemble/exact_lanes_w4.cpp
  src/dynamics/ensemble/exact_lanes_w8.cpp
  src/dynamics/ensemble/paper_lanes_w4.cpp
  src/dynamics/ensemble/paper_lanes_w8.cpp
  # analysis: studies on top of simulations (slow flow, activation, calibration, reproduction)
  src/analysis/calibration.cpp
  src/analysis/slow_flow.cpp
  src/analysis/slow_flow_equilibria.cpp
  src/analysis/effective_damping.cpp
  src/analysis/frequency_response.cpp
  src/analysis/reproduction.cpp
  src/analysis/report_runs.cpp
  # search: PSO, polish, the objective, batch evaluators, fronts
  src/search/pso.cpp
  src/search/mopso.cpp
  src/search/test_problems.cpp
  src/search/multi_objective.cpp
  src/search/robust.cpp
  src/search/executor.cpp
  src/search/ensemble_batch.cpp
  src/search/objective.cpp
  src/search/hardware_checks.cpp
  src/search/polish.cpp
  src/search/design_space.cpp
  src/search/optimize_options.cpp
  src/search/optimize_summary.cpp
  src/search/bounds_file.cpp
  src/search/optimization.cpp
  src/search/reference_runs.cpp
  src/search/optimization_multi.cpp
  src/search/checkpoint.cpp
  src/search/checkpoint_file.cpp
  src/search/companion_runs.cpp
  src/search/pareto_fronts.cpp
  src/search/evaluation/nominal_evaluator.cpp
  src/search/evaluation/robust_evaluator.cpp
  src/search/evaluation/robust_placement.cpp
  src/search/evaluation/counting_evaluator.cpp
  src/search/algorithms/search_loop.cpp
  src/search/algorithms/pso_algorithm.cpp
  src/search/algorithms/de_algorithm.cpp
  src/search/algorithms/mopso_algorithm.cpp
  src/search/compare.cpp
  src/search/compare_lockstep.cpp
  src/search/compare_maps.cpp
  src/search/compare_options.cpp
  src/search/compare_points.cpp
  src/search/compare_runs.cpp
  src/search/compare_searches.cpp
  src/search/shared_executor.cpp
  src/search/landscape.cpp
  src/search/convergence.cpp
  src/search/cross_check.cpp
  # report: writers only (JSON, Markdown, CSV, HTML, figures)
  src/report/summary.cpp
  src/report/opt_report.cpp
  src/report/opt_report_markdown.cpp
  src/report/opt_report_files.cpp
  src/report/hardware_report.cpp
  src/report/convergence_report.cpp
  src/report/report.cpp
  src/report/figures.cpp
  src/report/comparison_report.cpp
  src/report/comparison_common.cpp
  src/report/comparison_axes.cpp
  src/report/comparison_maps.cpp
  src/report/landscape_report.cpp
  src/report/reproduction_tables.cpp
  src/report/web_page.cpp
  src/report/run_facts.cpp
  src/report/run_page.cpp
  src/report/summary_card.cpp
  src/report/comparison_page.cpp
  src/report/landscape_page.cpp
  src/report/web_assets.cpp
)
add_library(absorber::absorber ALIAS absorber)
# A unity build: 8 of the library's files compiled as one, so the headers they share (the JSON
# library, Eigen, the standard library, the model) are parsed once a unit instead of once a file
# (bench/README.md, "The build": about half the library's compile time). A file's helpers in an
# anonymous namespace share that unit with its neighbours' helpers, so give them names of their own
# (or one shared declaration in a header). -DABSORBER_UNITY=OFF compiles every file alone.
option(ABSORBER_UNITY "Compile the library's files in unity units of 8" ON)
if(ABSORBER_UNITY)
  set_target_properties(absorber PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  # The 4- and 8-lane kernels are compiled for another instruction set (below): they stay out of
  # the units, as a unit has one set of flags (CMake would leave them out for their own
  # COMPILE_OPTIONS anyway; said here so that it stays so). web_assets.cpp stays out for its own
  # definitions likewise. The one-lane path's files (the ensemble's driver, its W = 1 kernels, the
  # exact model's scalar kernel) stay alone too: in a unit their code came out ~3 % slower per run
  # (bench_ensemble, W = 1: 51.7 against 49.3-50.2 ms, interleaved runs on an idle machine).
  set_source_files_properties(src/dynamics/ensemble/lane_kernels_w4.cpp src/dynamics/ensemble/exact_lanes_w4.cpp
                              src/dynamics/ensemble/lane_kernels_w8.cpp src/dynamics/ensemble/exact_lanes_w8.cpp
                              src/dynamics/ensemble/paper_lanes_w4.cpp src/dynamics/ensemble/paper_lanes_w8.cpp
                              src/dynamics/ensemble/ensemble.cpp src/dynamics/ensemble/lane_kernels_w1.cpp
                              src/dynamics/ensemble/exact_lanes.cpp
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# Precompiled headers: the JSON library and Eigen, which most files include through the public
# headers, parsed once per target instead of once per file (bench/README.md, "The build").
# -DABSORBER_PCH=OFF for a compiler cache that does not take precompiled headers.
option(ABSORBER_PCH "Precompile the heaviest common headers" ON)
if(ABSORBER_PCH)
  target_precompile_headers(absorber PRIVATE <nlohmann/json.hpp> <Eigen/Dense> <algorithm> <cmath> <functional>
                            <map> <memory> <optional> <sstream> <string> <vector>)
  # The lanes' files are compiled for another instruction set: a header precompiled without it
  # does not apply to them (and Eigen refuses -mavx512f without -mfma).
  set_source_files_properties(src/dynamics/ensemble/lane_kernels_w4.cpp src/dynamics/ensemble/exact_lanes_w4.cpp
                              src/dynamics/ensemble/lane_kernels_w8.cpp src/dynamics/ensemble/exact_lanes_w8.cpp
                              src/dynamics/ensemble/paper_lanes_w4.cpp src/dynamics/ensemble/paper_lanes_w8.cpp
                              PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()
# The ensemble integrator's lanes: one file per register width, chosen at run time
# (ensemble_width()); no contraction to FMA anywhere on the kernel's path, so every width and the
# scalar path do the same operations and a lane's numbers are those of a run alone.
set_source_files_properties(src/dynamics/ensemble/lane_kernels_w4.cpp src/dynamics/ensemble/exact_lanes_w4.cpp
                            src/dynamics/ensemble/paper_lanes_w4.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(src/dynamics/ensemble/lane_kernels_w8.cpp src/dynamics/ensemble/exact_lanes_w8.cpp
                            src/dynamics/ensemble/paper_lanes_w8.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f")
if(ABSORBER_SANITIZE)
  # The sanitized suite runs nearly every simulation through the ensemble's SIMD lanes, and with
  # AddressSanitizer checking each of their vector loads and stores (spilled at -O1) the longest
  # sanitized case took 535 s against 16.5 s unsanitized. The 4- and 8-lane kernels keep UBSan and
  # leave ASan out, at -O2 (measured: that case then takes 69 s). Their memory is still checked
  # through the same templates at one lane: the W = 1 kernels, which every single run uses, stay
  # address-checked (at -O2), and so do the driver (ensemble.cpp) and the batch evaluator.
  set_property(SOURCE src/dynamics/ensemble/ensemble.cpp src/dynamics/ensemble/lane_kernels_w1.cpp
                      src/dynamics/ensemble/exact_lanes.cpp src/search/ensemble_batch.cpp
               APPEND PROPERTY COMPILE_OPTIONS -O2)
  set_property(SOURCE src/dynamics/ensemble/lane_kernels_w4.cpp src/dynamics/ensemble/lane_kernels_w8.cpp
                      src/dynamics/ensemble/exact_lanes_w4.cpp src/dynamics/ensemble/exact_lanes_w8.cpp
                      src/dynamics/ensemble/paper_lanes_w4.cpp src/dynamics/ensemble/paper_lanes_w8.cpp
               APPEND PROPERTY COMPILE_OPTIONS -O2 -fno-sanitize=address)
endif()
target_compile_options(absorber PRIVATE -ffp-contract=off)
# The report pages' script and style (src/report/web/) and the chart library that npm ci installed
# from package-lock.json, embedded into the library (web_assets.cpp). Without node_modules the
# pages fall back to gnuplot images and say so; run npm ci (./setup.sh does) and re-run cmake.
set(ABSORBER_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/report/web)
set(ABSORBER_CHART_JS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/echarts/dist/echarts.min.js)
set(web_defs "ABSORBER_WEB_DIR=\"${ABSORBER_WEB_DIR}\"")
set(web_deps ${ABSORBER_WEB_DIR}/report.js ${ABSORBER_WEB_DIR}/report.css)
if(EXISTS ${ABSORBER_CHART_JS})
  list(APPEND web_defs "ABSORBER_CHART_JS=\"${ABSORBER_CHART_JS}\"")
  list(APPEND web_deps ${ABSORBER_CHART_JS})
  message(STATUS "report pages: interactive figures (ECharts from node_modules)")
else()
  message(STATUS "report pages: no chart library (node_modules/echarts missing: run npm ci); gnuplot images instead")
endif()
set_source_files_properties(src/report/web_assets.cpp PROPERTIES COMPILE_DEFINITIONS "${web_defs}" OBJECT_DEPENDS "${web_deps}")
target_include_directories(absorber PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The internal headers (src/<layer>/*.hpp): for the library itself and the project's own programs,
# tests and benchmarks (target absorber_internal), never installed.
target_include_directories(absorber PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
add_library(absorber_internal INTERFACE)
target_include_directories(absorber_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(absorber_internal INTERFACE absorber)
target_compile_options(absorber PRIVATE -Wall -Wextra -Wpedantic)
# SUNDIALS stays private: no SUNDIALS type appears in a public header.
target_link_libraries(absorber
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE NLopt::nlopt SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared)

# The programs' shared command-line code, compiled once (it was one of the heaviest files of the
# build, compiled five times).
add_library(absorber_cli STATIC apps/cli_common.cpp)
target_link_libraries(absorber_cli PUBLIC absorber_internal CLI11::CLI11)
target_compile_options(absorber_cli PRIVATE -Wall -Wextra)
foreach(app absorber-sim absorber-opt absorber-report absorber-compare absorber-landscape)
  string(REPLACE "-" "_" src ${app})
  add_executable(${app} apps/${src}.cpp)
  target_link_libraries(${app} PRIVATE absorber_cli)
  target_compile_options(${app} PRIVATE -Wall -Wextra)
endforeach()

# The MPI batch executor of absorber-opt and absorber-compare: built when MPI is there (Debian
# libopenmpi-dev); without it both run on their threads only.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  foreach(app absorber-opt absorber-compare)
    target_sources(${app} PRIVATE apps/mpi_executor.cpp)
    target_link_libraries(${app} PRIVATE MPI::MPI_CXX)
    target_compile_definitions(${app} PRIVATE ABSORBER_WITH_MPI)
  endforeach()
  message(STATUS "MPI found: absorber-opt and absorber-compare run under mpirun")
else()
  message(STATUS "MPI not found: absorber-opt and absorber-compare without the MPI executor (apt-get install libopenmpi-dev)")
endif()

# The Python module `absorber` (Debian pybind11-dev, python3-numpy): build/python/,
# installed beside Python's site packages by cmake --install.
# Debian's interpreter, for which python3-numpy and python3-pytest are installed (not one a
# version manager put first on PATH).
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND NOT ABSORBER_SANITIZE)  # an instrumented module cannot load into an uninstrumented python3
  set_target_properties(absorber PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into a shared module
  pybind11_add_module(absorber_python MODULE python/absorber_module.cpp)
  target_link_libraries(absorber_python PRIVATE absorber_internal)
  set_target_properties(absorber_python PROPERTIES OUTPUT_NAME absorber LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  configure_file(python/absorber.pyi ${CMAKE_BINARY_DIR}/python/absorber.pyi COPYONLY)
  # Where Debian's python3 looks under a prefix (/usr/local/lib/python3.X/dist-packages for the
  # default prefix); -DABSORBER_PYTHON_DIR=... for another layout.
  execute_process(COMMAND ${PYTHON_EXECUTABLE} -c "import sys; print(f'lib/python{sys.version_info.major}.{sys.version_info.minor}/dist-packages')"
                  OUTPUT_VARIABLE ABSORBER_PYTHON_DEFAULT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(ABSORBER_PYTHON_DIR ${ABSORBER_PYTHON_DEFAULT_DIR} CACHE STRING "install directory of the Python module, under the prefix")
  install(TARGETS absorber_python LIBRARY DESTINATION ${ABSORBER_PYTHON_DIR})
  install(FILES python/absorber.pyi DESTINATION ${ABSORBER_PYTHON_DIR})
  message(STATUS "pybind11 found: the Python module absorber is built into build/python")
else()
  message(STATUS "pybind11 not found: no Python module (apt-get install pybind11-dev python3-dev)")
endif()

# A design script: sweeps one bound and calls the optimiser (also the find_package example).
add_executable(absorber-sweep apps/sweep_mass_bound.cpp)
target_link_libraries(absorber-sweep PRIVATE absorber)

# cmake --install: headers, library, programs, and a package config for find_package(absorber).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS absorber EXPORT absorberTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS absorber-sim absorber-opt absorber-report absorber-compare absorber-landscape absorber-sweep RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The bounds files, found by name from any directory (apps/cli_common.cpp, find_bounds_file): beside
# the installed programs, at the configured prefix, or (a build tree's programs) in the sources.
install(DIRECTORY bounds/ DESTINATION ${CMAKE_INSTALL_DATADIR}/absorber/bounds FILES_MATCHING PATTERN "*.json")
target_compile_definitions(absorber_cli PRIVATE ABSORBER_DATADIR_RELATIVE="${CMAKE_INSTALL_DATADIR}"
  ABSORBER_INSTALLED_BOUNDS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/absorber/bounds"
  ABSORBER_SOURCE_BOUNDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bounds")
install(DIRECTORY include/absorber DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})  # the public headers only
install(EXPORT absorberTargets NAMESPACE absorber:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/absorber)
configure_package_config_file(cmake/absorberConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/absorberConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/absorber)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/absorberConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/absorberConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/absorberConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/absorber)

if(ABSORBER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ABSORBER_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ABSORBER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
