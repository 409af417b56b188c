cmake_minimum_required(VERSION 3.16)
# C is enabled because PCL's and ROS's CMake configs need it (see DESIGN.md).
project(arbor VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(DEFINED ENV{CI})
  set(_werror_default ON)
else()
  set(_werror_default OFF)
endif()
option(ARBOR_WERROR "Treat warnings as errors (on by default in CI)" ${_werror_default})
option(ARBOR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ARBOR_BUILD_BENCH "Build the benchmarks" ON)
option(ARBOR_FUZZ "Build the libFuzzer targets in fuzz/ (clang; use scripts/fuzz.sh)" OFF)
option(ARBOR_UNITY_TESTS "Compile the test executables as unity builds (faster)" ON)
option(ARBOR_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# `make test-sanitize-quick` (and `make test-arm64`): the libraries and their unit tests only; no
# `arbor`, node, benchmarks, pipeline library or the tests that drive them end to end.
option(ARBOR_UNIT_TESTS_ONLY "Build only the libraries and their unit tests" OFF)
# Test timeouts are multiplied by this (the sanitizers slow the end-to-end tests 9-19x).
set(ARBOR_TEST_TIMEOUT_SCALE 1 CACHE STRING "Multiplier of every test's timeout")
if(ARBOR_SANITIZE)
  # Every target (libraries, apps, tests, the ROS node) is instrumented, so a bad access anywhere in
  # the project aborts the test that made it. UB is not recoverable: the first report fails the test.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# No fused multiply-adds the source did not ask for: GCC contracts a*b+c into one FMA by default
# in C++ wherever the CPU has it (every aarch64, x86 only with -mfma/-march=native), which rounds
# once instead of twice; the same source then gives other bits on the robot's ARM computer than on
# an x86 laptop. With contraction off, ArborSLAM's own arithmetic is the same on both (measured:
# docs/testing.md, "ARM64"); glibc's libm already agrees on FMA-capable CPUs.
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_library(arbor_warnings INTERFACE)
# C++ only: the one C source compiled here is the reference LZF codec, built as its authors wrote it.
set(_arbor_warning_flags -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
                         -Woverloaded-virtual)
target_compile_options(arbor_warnings INTERFACE "$<$<COMPILE_LANGUAGE:CXX>:${_arbor_warning_flags}>")
if(ARBOR_WERROR)
  target_compile_options(arbor_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(PNG REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
# ROS 2 bags without ROS 2: MCAP chunks (zstd, lz4, CRC32 from zlib) and rosbag2's SQLite storage.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
# PCD's binary_compressed: the reference LZF (liblzf-dev) compiled into arbor_io from the sources
# Debian ships for embedding (liblzf::embed), with the hash table cleared before each call
# (INIT_HTAB=1): the shared library leaves it uninitialised, and its header warns that the same
# input may then compress to other bytes on another run; outputs must be reproducible. STRICT_ALIGN=1
# too: on x86 it otherwise compares two bytes by a misaligned 16-bit load (undefined behaviour, which
# UBSan in `make test-sanitize-quick` reports); the byte compare gives the same output everywhere.
find_package(liblzf CONFIG REQUIRED)
include(cmake/ArborRos.cmake)  # optional ROS1: ARBOR_WITH_ROS -> ARBOR_HAVE_ROS

# Test data lives beside the repository (../shared/data); ARBOR_DATA_DIR in the environment overrides it.
set(ARBOR_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

include(cmake/ArborModule.cmake)
add_subdirectory(src/arbor)
if(NOT ARBOR_UNIT_TESTS_ONLY)
  add_subdirectory(apps/arbor)
  if(ARBOR_HAVE_ROS)
    target_link_libraries(arbor PRIVATE arbor::ros)  # bag input for run/compare/info/simulate
  endif()
  target_link_libraries(arbor PRIVATE arbor::ros2)  # ROS 2 bags: always (no ROS 2 needed)
endif()

if(ARBOR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(ARBOR_BUILD_BENCH AND NOT ARBOR_UNIT_TESTS_ONLY)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(ARBOR_FUZZ)
  add_subdirectory(fuzz)
endif()

# The ROS1 node (optional): links arbor::ros and arbor_ros_node_deps.
if(ARBOR_HAVE_ROS AND NOT ARBOR_UNIT_TESTS_ONLY AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ros/CMakeLists.txt)
  add_subdirectory(ros)
endif()
