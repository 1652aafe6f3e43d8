find_package(GTest REQUIRED)
include(GoogleTest)

# Every test file in one executable (absorber_tests), with the internal headers too
# (absorber_internal: src/ on the include path). With ABSORBER_UNITY its files are compiled in
# unity units of 8, so the headers they share (GoogleTest, the JSON library, Eigen, the library's)
# are parsed once a unit instead of once a file (bench/README.md, "The build"); a test file's
# helpers in an anonymous namespace then share a unit with its neighbours', so they need names of
# their own. Each test still runs in a process of its own (gtest_discover_tests).
set(ABSORBER_TEST_FILES
  test_quadrature.cpp test_butcher.cpp test_fast_trig.cpp test_integrator.cpp test_ensemble.cpp
  test_run_batch.cpp test_mode_shape.cpp test_coefficients.cpp test_impact.cpp
  test_impact_footprint.cpp test_energy.cpp test_metrics.cpp test_simulate.cpp test_scenario.cpp
  test_exact_model.cpp test_floating_frame.cpp test_slow_flow.cpp test_pso.cpp test_convergence.cpp
  test_restarts.cpp test_mopso.cpp test_mopso_algorithm.cpp test_robust.cpp
  test_robust_validation.cpp test_robust_modes.cpp test_robust_placement.cpp test_optimize.cpp
  test_optimize_multi.cpp test_faults.cpp test_checkpoint_journal.cpp test_algorithms.cpp
  test_de.cpp test_families.cpp test_family_registry.cpp test_tmd_end_stops.cpp
  test_hardware_checks.cpp test_compare.cpp test_compare_executor.cpp test_compare_lockstep.cpp test_compare_references.cpp
  test_effective_damping.cpp test_compare_axes.cpp test_compare_maps.cpp test_web_page.cpp
  test_report_links.cpp test_cli.cpp test_cli_defaults.cpp)
add_executable(absorber_tests ${ABSORBER_TEST_FILES})
target_link_libraries(absorber_tests PRIVATE absorber_internal GTest::gtest_main
                      SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared)  # test_integrator drives ARKStep itself
target_compile_definitions(absorber_tests PRIVATE
  ABSORBER_SIM="$<TARGET_FILE:absorber-sim>"
  ABSORBER_OPT="$<TARGET_FILE:absorber-opt>"
  ABSORBER_REPORT="$<TARGET_FILE:absorber-report>"
  ABSORBER_COMPARE="$<TARGET_FILE:absorber-compare>"
  ABSORBER_LANDSCAPE="$<TARGET_FILE:absorber-landscape>"
  ABSORBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The tests that run the programs.
add_dependencies(absorber_tests absorber-sim absorber-opt absorber-report absorber-compare absorber-landscape)
if(ABSORBER_UNITY)
  set_target_properties(absorber_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
if(ABSORBER_PCH)
  target_precompile_headers(absorber_tests PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Dense> <algorithm> <cmath>
                            <filesystem> <fstream> <sstream> <string> <vector>)
endif()
gtest_discover_tests(absorber_tests DISCOVERY_TIMEOUT 120)

# absorber-opt under mpirun -np 2 against its threaded run, when MPI was found.
find_program(MPIRUN mpirun)
if(MPI_CXX_FOUND AND MPIRUN)
  add_test(NAME Mpi.SameOptimumAsThreads COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(Mpi.SameOptimumAsThreads PROPERTIES TIMEOUT 300)
  # absorber-compare under mpirun -np 2 (one run-wide executor: every search and sweep) against its threaded run.
  add_test(NAME Mpi.CompareSameStudyAsThreads COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_compare_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(Mpi.CompareSameStudyAsThreads PROPERTIES TIMEOUT 600)
endif()

# The Python module against the programs, and the example design script, when built.
if(TARGET absorber_python)
  add_test(NAME Python.Module COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME Python.ExampleSweepR COMMAND ${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/sweep_r.py --points 3 --t-end 30
           --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_r.png)
  set_tests_properties(Python.Module Python.ExampleSweepR PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ABSORBER_SIM=$<TARGET_FILE:absorber-sim>;ABSORBER_OPT=$<TARGET_FILE:absorber-opt>;ABSORBER_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  set_tests_properties(Python.ExampleSweepR PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*sweep_r.png")
endif()

# Faults injected into real absorber-opt runs (tests/fault_injection.py): SIGINT and SIGKILL at 7
# seeded moments each across a restarted, a robust and a multi-objective run (21 a signal), chosen
# by progress over the run's stretches between checkpoints, each resume against the uninterrupted
# run's files; a file size limit during a checkpoint's write; checkpoints with bytes changed or cut.
# The problems are small copies of bounds/ files on a 6 s horizon (fault_injection.py, problem_file).
foreach(mode interrupt disk-full corrupt)
  foreach(problem nominal robust multi)
    if(mode STREQUAL "interrupt" OR problem STREQUAL "nominal")
      add_test(NAME Faults.${mode}.${problem}
        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fault_injection.py ${mode} ${problem} $<TARGET_FILE:absorber-opt> ${PROJECT_SOURCE_DIR})
      set_tests_properties(Faults.${mode}.${problem} PROPERTIES TIMEOUT 300)
    endif()
  endforeach()
endforeach()
if(MPI_CXX_FOUND AND MPIRUN)
  # A worker rank killed under mpirun: the job ends, and its checkpoint resumes on threads.
  add_test(NAME Faults.rank-kill.robust
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fault_injection.py rank-kill robust $<TARGET_FILE:absorber-opt> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Faults.rank-kill.robust PROPERTIES TIMEOUT 300)
endif()

# find_package(absorber) from a separate project after cmake --install.
add_test(NAME Install.ConsumerProjectBuildsAndRuns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.ConsumerProjectBuildsAndRuns PROPERTIES TIMEOUT 300)

# An independent implementation (Python/SciPy, bench/scipy_peer.py): the whole paper model written
# again from the paper (mode shape, coefficients, impact, integration, metrics); peak, t_a and
# residual of the Sec 8 design over 100 s must agree to 1e-3 relative.
add_test(NAME Peer.ScipyAgreesOnTheSec8Design
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/scipy_peer.py --sim $<TARGET_FILE:absorber-sim> --check)
set_tests_properties(Peer.ScipyAgreesOnTheSec8Design PROPERTIES TIMEOUT 300)

# report.html through the real programs: valid HTML, one embedded image per figure,
# nothing outside the page, the run without gnuplot, the reproduction table against its JSON,
# and absorber-report rebuilding the same page from the files.
foreach(case sim no-gnuplot opt hostile)
  add_test(NAME Report.${case} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py ${PROJECT_BINARY_DIR} ${case})
  set_tests_properties(Report.${case} PROPERTIES TIMEOUT 300)
endforeach()

# The report pages in a real browser: headless Debian Chromium driven by puppeteer-core (npm,
# package-lock.json); no network, no console error, every figure drawn, a click on a front member
# changes the response figure, the summary card shows the run's numbers. Screenshots at 1280 px in
# browser-screenshots/. Skipped (exit 77) without Chromium, node or the npm packages.
add_test(NAME Browser.ReportPages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Browser.ReportPages PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)

# The layer rule (cmake/check_layers.cmake): no include runs from a lower layer to a higher one, and
# no public header includes an internal one. The two fixtures under tests/layers/ break one rule
# each; the check must find exactly that violation (so it cannot pass by checking nothing).
add_test(NAME Architecture.LayersIncludeOnlyDownwards
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME Architecture.CheckFindsAnUpwardInclude
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/upward -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Architecture.CheckFindsAnUpwardInclude PROPERTIES
  PASS_REGULAR_EXPRESSION "1 violation\\(s\\).*src/model/bad.hpp \\(layer model\\): includes \"absorber/analysis/slow_flow.hpp\" of the higher layer analysis")
add_test(NAME Architecture.CheckFindsAPublicHeaderIncludingAnInternalOne
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/private -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Architecture.CheckFindsAPublicHeaderIncludingAnInternalOne PROPERTIES
  PASS_REGULAR_EXPRESSION "1 violation\\(s\\).*include/absorber/model/leaky.hpp \\(public\\): includes the internal header \"model/internal.hpp\"")

# The repository stands on its own (tests/check_docs.sh): no tracked file but .ci/ refers to a file
# outside it; every relative link (and #anchor) in README.md and docs/*.md resolves and every docs
# page is linked from README.md; the user-facing pages carry no issue or session numbers. Each
# check first finds exactly the faults planted in a fixture, so it cannot pass by checking nothing.
add_test(NAME Docs.NoReferenceOutsideRepository COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh ${PROJECT_SOURCE_DIR} outside)
add_test(NAME Docs.RelativeLinksResolve COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh ${PROJECT_SOURCE_DIR} links)
add_test(NAME Docs.NoIssueOrSessionNumbers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.sh ${PROJECT_SOURCE_DIR} numbers)
set_tests_properties(Docs.NoReferenceOutsideRepository PROPERTIES PASS_REGULAR_EXPRESSION "checked [0-9]+ files .*: 0 found")
set_tests_properties(Docs.RelativeLinksResolve PROPERTIES PASS_REGULAR_EXPRESSION "checked [1-9][0-9]* relative links .*: 0 broken")

# The longest tests first on a new build directory: ctest -j starts tests by COST until it has
# timings of its own (build/Testing/Temporary/CTestCostData.txt), and in declaration order these
# would start last, one core waiting for them at the end. Seconds measured in one suite run on a
# 2-core machine shared with another build (load ~3; only their order matters; Bench.Smoke, 19 s, is
# bench/CMakeLists.txt's).
foreach(entry Browser.ReportPages:50 Mpi.CompareSameStudyAsThreads:44 Mpi.SameOptimumAsThreads:34
              Install.ConsumerProjectBuildsAndRuns:29 Peer.ScipyAgreesOnTheSec8Design:20 Python.Module:18
              Faults.interrupt.nominal:11 Faults.interrupt.robust:11 Faults.interrupt.multi:7)
  string(REPLACE ":" ";" pair "${entry}")
  list(GET pair 0 name)
  list(GET pair 1 seconds)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES COST ${seconds})
  endif()
endforeach()
