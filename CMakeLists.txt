# porelab: pore-scale DEM (porescale) upscaled to reservoir scale (upscale, calibrate, reservoir).
cmake_minimum_required(VERSION 3.25)
project(porelab VERSION 0.1.0 LANGUAGES C CXX)   # C is needed by FindHDF5

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(PORELAB_NATIVE "Compile for this machine's CPU (-march=native); off gives generic x86-64" ON)
option(PORELAB_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (gcc or clang)" OFF)
option(PORELAB_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; libraries instrumented, ASan + UBSan)" OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED COMPONENTS cvodes nvecserial)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(NLopt REQUIRED)
find_package(GTest REQUIRED)
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(MPI COMPONENTS C)   # optional: upscale run over MPI ranks (OpenMPI, libopenmpi-dev)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# No fused multiply-add contraction: the one-thread scatter and the threaded gather must round
# identically (bit-identical runs for any thread count), and results must not depend on -march.
add_compile_options(-ffp-contract=off)
if(PORELAB_NATIVE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()
add_compile_options($<$<CONFIG:Release>:-O3> $<$<CONFIG:Release>:-fno-math-errno>)
add_compile_definitions(PORELAB_VERSION="${PROJECT_VERSION}" $<$<CONFIG:Release>:EIGEN_NO_DEBUG>)
# Code whose speed does not matter compiles at -O1 in Release: the tests, the command-line front
# ends and the drivers (calibration, sweep runner, common I/O).  The engines (porescale, reservoir,
# upscale tables) stay at -O3.  -O1 halves the build of those targets and no test or benchmark
# runs slower (docs/decisions.md).
function(porelab_light_optimisation target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
endfunction()

# Sanitizer builds (docs/validation.md "Sanitizer and fuzz builds").  Every library is shared, so
# the link flags go on every target, not only the executables.
if(PORELAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PORELAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PORELAB_FUZZ needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation without libFuzzer's main() in the libraries; the fuzz targets link
  # -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Unity builds (batches of 8 sources per translation unit): the headers every source parses
# (toml11, nlohmann/json, fmt, Eigen) dominate the compile, and a fresh build takes 7.8 instead of
# 10.5 min on 2 cores.  Each source keeps its own anonymous-namespace names distinct.
option(PORELAB_UNITY "Compile each library's sources in batches (unity build)" ON)
set(PORELAB_UNITY_BATCH 8 CACHE STRING "Sources per unity translation unit")
if(PORELAB_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${PORELAB_UNITY_BATCH})
endif()

add_subdirectory(common)
add_subdirectory(porescale)
add_subdirectory(upscale)
add_subdirectory(calibrate)
add_subdirectory(reservoir)

enable_testing()
add_subdirectory(tests)
