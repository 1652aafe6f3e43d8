find_package(benchmark REQUIRED)
add_executable(bench_simulate bench_simulate.cpp)
target_link_libraries(bench_simulate PRIVATE absorber benchmark::benchmark)
