# A user's own project: builds the design script against the installed library.
cmake_minimum_required(VERSION 3.22)
project(absorber_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(absorber 0.1 REQUIRED)
add_executable(sweep ${SWEEP_SOURCE})
target_link_libraries(sweep PRIVATE absorber::absorber)
# Every public header in use, each step checked against a stated reference.
add_executable(public_api ${CMAKE_CURRENT_SOURCE_DIR}/public_api.cpp)
target_link_libraries(public_api PRIVATE absorber::absorber)
