# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.18)
project(aat VERSION 0.1.0 LANGUAGES CXX)

option(AAT_BUILD_TESTS "Build the unit and integration tests" ON)
option(AAT_WERROR "Treat compiler warnings as errors" OFF)
option(AAT_FUZZ "Build the libFuzzer targets of the input readers (fuzz/; clang only)" OFF)
option(AAT_MPI "Build the MPI workers of `mpirun -n N aat run` when MPI is found (docs/cluster.md)" ON)
option(AAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/test.sh --sanitize)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake"
     /usr/share/cmake/geographiclib)
include(aat_helpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(glog REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann video)
find_package(PROJ REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(exiv2 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(Threads REQUIRED)
# MPI is optional: without it `aat` is the same program, one process.
if(AAT_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  message(STATUS "aat: MPI found (${MPIEXEC_EXECUTABLE}): building the MPI workers")
else()
  message(STATUS "aat: no MPI: aat runs as one process")
endif()

include_directories(${CMAKE_CURRENT_SOURCE_DIR})

# The fuzz build (scripts/fuzz.sh): every library compiled with coverage
# instrumentation, AddressSanitizer and UndefinedBehaviorSanitizer; the fuzz
# targets in fuzz/ link libFuzzer's main.
if(AAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AAT_FUZZ=ON needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The sanitizer build of the whole suite (scripts/test.sh --sanitize): any
# UndefinedBehaviorSanitizer report aborts the test that caused it.
if(AAT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(AAT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()

if(AAT_BUILD_TESTS)
  add_library(aat_testing STATIC tests/gtest_main.cc tests/test_utils.h tests/test_utils.cc)
  target_include_directories(aat_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(aat_testing PUBLIC GTest::gtest GTest::gmock glog::glog SQLite::SQLite3)
endif()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(matching)
add_subdirectory(adjustment)
add_subdirectory(orientation)
add_subdirectory(simulation)
add_subdirectory(evaluation)
add_subdirectory(pipeline)
add_subdirectory(bench)
if(AAT_FUZZ)
  add_subdirectory(fuzz)
endif()
if(AAT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
