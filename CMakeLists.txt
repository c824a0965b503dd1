cmake_minimum_required(VERSION 3.25)
project(windfx VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WINDFX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WINDFX_WERROR "Treat warnings as errors" OFF)
option(WINDFX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(WINDFX_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(WINDFX_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; the fuzz preset)" OFF)
set(WINDFX_MPI AUTO CACHE STRING "MPI ranks for windfx run (Open MPI, C API): AUTO = when found, ON = required, OFF")
set_property(CACHE WINDFX_MPI PROPERTY STRINGS AUTO ON OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings and floating-point rules shared by every target. -ffp-contract=off keeps the
# compiler from fusing multiply-adds differently in vector and scalar loop tails, which would
# make a particle's result depend on where its chunk boundary fell.
add_library(windfx_warnings INTERFACE)
target_compile_options(windfx_warnings INTERFACE -Wall -Wextra -Wpedantic -ffp-contract=off
                       $<$<BOOL:${WINDFX_WERROR}>:-Werror>)
if(WINDFX_SANITIZE)
  target_compile_options(windfx_warnings INTERFACE -fsanitize=address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(windfx_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(WINDFX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WINDFX_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  # Every library is instrumented for coverage and checked by the sanitizers; only the fuzz
  # targets link libFuzzer's main.
  target_compile_options(windfx_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(windfx_warnings INTERFACE -fsanitize=address,undefined)
endif()

include(cmake/SimdKernels.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
if(WINDFX_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
elseif(WINDFX_MPI STREQUAL "AUTO")
  find_package(MPI QUIET COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND AND NOT WINDFX_MPI STREQUAL "OFF")
  message(STATUS "windfx: MPI ranks enabled (MPI ${MPI_CXX_VERSION})")
  set(WINDFX_WITH_MPI ON)
else()
  message(STATUS "windfx: MPI ranks disabled (no MPI found, or WINDFX_MPI=OFF)")
  set(WINDFX_WITH_MPI OFF)
endif()

add_subdirectory(core)
add_subdirectory(fields)
add_subdirectory(emitters)
add_subdirectory(engine)
add_subdirectory(examples)

if(WINDFX_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

if(WINDFX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(WINDFX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
