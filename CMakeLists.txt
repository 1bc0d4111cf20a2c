cmake_minimum_required(VERSION 3.16)
project(coagflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(COAGFLOW_SINGLE_PRECISION "Use float for particle and fluid state" OFF)
option(COAGFLOW_MIXED_PRECISION "Positions in double, every other field in float" OFF)
if(COAGFLOW_SINGLE_PRECISION AND COAGFLOW_MIXED_PRECISION)
  message(FATAL_ERROR "COAGFLOW_SINGLE_PRECISION and COAGFLOW_MIXED_PRECISION exclude each other: pick one (or neither, for double)")
endif()
option(COAGFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COAGFLOW_BUILD_PERF "Build the Google Benchmark suite" ON)
option(COAGFLOW_FORCE_SERIAL "Run every kernel on Kokkos::Serial" OFF)
option(COAGFLOW_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# The kernels' device layout on the host (core/layout.hpp): one row and one
# particle a thread, no vector batches or home shares, so that the code path
# a GPU runs runs, and is tested, on a CPU.
option(COAGFLOW_DEVICE_LAYOUT "Host build that takes the kernels' device (GPU) layout" OFF)
# -march=native: the host's vector units and FMA (about 8-10% faster on the
# LAMMPS comparison scenes, perf/RESULTS.md §8). Turn it off for a binary that
# must run on another machine; CUDA builds never take it.
option(COAGFLOW_NATIVE "Compile host code for this machine's processor (-march=native)" ON)

# Kokkos: users with their own pass -DKokkos_ROOT=...; scripts/setup.sh
# builds one into $COAGFLOW_CACHE/kokkos-openmp (default
# ~/.cache/coagflow/kokkos-openmp), where it is looked for last.
if(DEFINED ENV{COAGFLOW_CACHE})
  set(COAGFLOW_CACHE_DIR "$ENV{COAGFLOW_CACHE}")
else()
  set(COAGFLOW_CACHE_DIR "$ENV{HOME}/.cache/coagflow")
endif()
list(APPEND CMAKE_PREFIX_PATH "${COAGFLOW_CACHE_DIR}/kokkos-openmp")
find_package(Kokkos 3.4 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_path(TOMLPLUSPLUS_INCLUDE toml++/toml.h REQUIRED)
find_path(CLI11_INCLUDE CLI/CLI.hpp REQUIRED)

# Warnings for coagflow's own code (an error in CI: COAGFLOW_WERROR=ON).
# Host compilers only: nvcc's host passes would warn about Kokkos' headers.
option(COAGFLOW_WERROR "Treat compiler warnings as errors" OFF)
set(COAGFLOW_WARNING_FLAGS "")
if(NOT "CUDA" IN_LIST Kokkos_DEVICES AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(COAGFLOW_WARNING_FLAGS -Wall -Wextra)
  if(COAGFLOW_WERROR)
    list(APPEND COAGFLOW_WARNING_FLAGS -Werror)
  endif()
endif()

if(COAGFLOW_SANITIZE)
  # -fno-sanitize-recover: an undefined-behaviour report stops the program
  # (UBSan's default is to print and go on), so it fails its test.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE COAGFLOW_GIT_REV OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT COAGFLOW_GIT_REV)
  set(COAGFLOW_GIT_REV "unknown")
endif()
# A commit moves HEAD's branch file: configure again, so that a run's
# summary.json names the commit its binary was built from.
execute_process(COMMAND git rev-parse --absolute-git-dir WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE COAGFLOW_GIT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE COAGFLOW_GIT_BRANCH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
foreach(ref HEAD ${COAGFLOW_GIT_BRANCH} packed-refs)
  if(COAGFLOW_GIT_DIR AND EXISTS ${COAGFLOW_GIT_DIR}/${ref})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${COAGFLOW_GIT_DIR}/${ref})
  endif()
endforeach()

# One static library per layer, linked the way the layers depend on each
# other (README, "Layout"): core <- kernels <- drivers, core <- fluid <- drivers.
# A lower layer that called into a higher one would not link.
function(coagflow_layer target)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${ARGN})
  list(FILTER sources EXCLUDE REGEX ".*/drivers/main\\.cpp$")
  add_library(${target} STATIC ${sources})
  target_compile_options(${target} PRIVATE ${COAGFLOW_WARNING_FLAGS})
endfunction()
coagflow_layer(coagflow_core ${CMAKE_SOURCE_DIR}/core/*.cpp)
coagflow_layer(coagflow_kernels ${CMAKE_SOURCE_DIR}/kernels/*.cpp)
coagflow_layer(coagflow_fluid ${CMAKE_SOURCE_DIR}/fluid/*.cpp)
coagflow_layer(coagflow_lib ${CMAKE_SOURCE_DIR}/drivers/*.cpp)
# Version and git revision in one generated file (rewritten only when they
# change), not in a definition that recompiles the whole library each commit.
configure_file(${CMAKE_SOURCE_DIR}/drivers/version.cpp.in ${CMAKE_BINARY_DIR}/generated/version.cpp @ONLY)
target_sources(coagflow_lib PRIVATE ${CMAKE_BINARY_DIR}/generated/version.cpp)
# toml++ clashes with CUDA's __noinline__ macro: its users hold no kernels,
# so nvcc_wrapper compiles them as plain host code.
if("CUDA" IN_LIST Kokkos_DEVICES)
  set_source_files_properties(core/scene/scene_io.cpp drivers/scene_json.cpp drivers/sweep_file.cpp
                              PROPERTIES COMPILE_OPTIONS "--host-only")
endif()
# What every layer shares (the settings below reach all of them through core).
target_include_directories(coagflow_core PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(coagflow_core PRIVATE ${TOMLPLUSPLUS_INCLUDE})
target_link_libraries(coagflow_core PUBLIC Kokkos::kokkos)
target_link_libraries(coagflow_kernels PUBLIC coagflow_core)
target_link_libraries(coagflow_fluid PUBLIC coagflow_core)
# The driver layer (the run, its outputs, the command line); tests and
# benchmarks link it and so get every layer.
target_include_directories(coagflow_lib PUBLIC ${TOMLPLUSPLUS_INCLUDE} ${CLI11_INCLUDE} ${HDF5_INCLUDE_DIRS})
target_link_libraries(coagflow_lib PUBLIC coagflow_kernels coagflow_fluid Eigen3::Eigen ${HDF5_C_LIBRARIES}
                                          nlohmann_json::nlohmann_json)
if(COAGFLOW_SINGLE_PRECISION)
  target_compile_definitions(coagflow_core PUBLIC COAGFLOW_SINGLE_PRECISION)
endif()
if(COAGFLOW_MIXED_PRECISION)
  target_compile_definitions(coagflow_core PUBLIC COAGFLOW_MIXED_PRECISION)
endif()
if(COAGFLOW_FORCE_SERIAL)
  target_compile_definitions(coagflow_core PUBLIC COAGFLOW_FORCE_SERIAL)
endif()
if(COAGFLOW_DEVICE_LAYOUT)
  target_compile_definitions(coagflow_core PUBLIC COAGFLOW_DEVICE_LAYOUT)
endif()
# No errno from the maths library (coagflow never reads it): sqrt is then
# one instruction instead of a test and a possible call, and loops of roots
# vectorize (PairEvaluator's JKR roots). Results are the same to the bit.
if(NOT "CUDA" IN_LIST Kokkos_DEVICES AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(coagflow_core PUBLIC -fno-math-errno)
endif()
# No contraction of a*b+c into FMA on the host, whatever the target
# processor: results stay the same to the bit across code paths (vector
# lanes, batches, one row order) and exact cancellations (Newton's third law,
# torque balance) stay exact (docs/determinism.md).
if(NOT "CUDA" IN_LIST Kokkos_DEVICES AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(coagflow_core PUBLIC -ffp-contract=off)
endif()
if(COAGFLOW_NATIVE AND NOT "CUDA" IN_LIST Kokkos_DEVICES)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native COAGFLOW_HAS_MARCH_NATIVE)
  if(COAGFLOW_HAS_MARCH_NATIVE)
    target_compile_options(coagflow_core PUBLIC -march=native)
    # GCC: indexed loads in vector loops (the record batches' gathers) as
    # scalar loads put together, not gather instructions: a cubic-block step
    # took 5 % less CPU time on the AMD EPYC of perf/RESULTS.md (§8, no
    # gather instructions).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      check_cxx_compiler_flag(-mtune-ctrl=^use_gather COAGFLOW_HAS_TUNE_CTRL_GATHER)
      if(COAGFLOW_HAS_TUNE_CTRL_GATHER)
        target_compile_options(coagflow_core PUBLIC -mtune-ctrl=^use_gather,^use_gather_2parts,^use_gather_4parts)
      endif()
    endif()
  endif()
endif()

if(EXISTS ${CMAKE_SOURCE_DIR}/drivers/main.cpp)
  add_executable(coagflow drivers/main.cpp)
  target_link_libraries(coagflow PRIVATE coagflow_lib)
  target_compile_options(coagflow PRIVATE ${COAGFLOW_WARNING_FLAGS})
endif()

if(COAGFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COAGFLOW_BUILD_PERF AND EXISTS ${CMAKE_SOURCE_DIR}/perf/CMakeLists.txt)
  add_subdirectory(perf)
endif()
