# Traverse: a 4D/RCS controller for small off-road robots (see README.md and docs/).
cmake_minimum_required(VERSION 3.25)
project(traverse VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(TRAVERSE_BUILD_TESTS "Build the unit and integration tests" ON)
option(TRAVERSE_BUILD_BENCH "Build the benchmarks in bench/ (host only)" ON)
option(TRAVERSE_WERROR "Treat warnings in Traverse's own code as errors" ON)
option(TRAVERSE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
set(TRAVERSE_SANITIZE "" CACHE STRING "Sanitizers for every target: address;undefined or thread")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/toolchain/cmake)
include(TraverseOptions)
include(TraverseGeographicLib)

find_package(Threads REQUIRED)
include(TraverseSodium)
include(TraverseCompression)

# Everything includes from the repository root: #include "firmware_like/rcs/channel.hpp".
include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(firmware_like)
add_subdirectory(drivers)
add_subdirectory(perception)
add_subdirectory(mapping)
add_subdirectory(planning)
# Host only: the simulator with its lockstep runner, the tools, and the operator station.
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(sim)
  add_subdirectory(tools)
  add_subdirectory(ocu)
endif()
include(TraversePackaging)  # .deb packages of the vehicle image: toolchain/package.sh

if(TRAVERSE_BUILD_TESTS)
  enable_testing()
  include(TraverseTesting)
  add_subdirectory(tests)
endif()

if(TRAVERSE_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

if(TRAVERSE_BUILD_BENCH AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(bench)
endif()
