cmake_minimum_required(VERSION 3.25)
project(ftsim VERSION 0.1.0 LANGUAGES CXX)

# Options --------------------------------------------------------------------
option(FTSIM_SANITIZE "Build every ftsim target with AddressSanitizer + UBSan" OFF)
option(FTSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FTSIM_BUILD_BENCH "Build the benchmark programs in bench/" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every executable (ftsim, ftsim-coproc, tests, benchmarks) lands in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(cmake/FtsimTargets.cmake)

# Dependencies: Debian 12 packages (scripts/install-deps.sh) -------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(SQLite3 REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)

# Libraries, lowest first: dependencies point one way (docs/architecture.md) ------------
add_subdirectory(base)
add_subdirectory(timing)
add_subdirectory(vision)
add_subdirectory(world)
add_subdirectory(nav)
add_subdirectory(voter)
add_subdirectory(coproc)
add_subdirectory(rh_proc)
add_subdirectory(fault_injection)
add_subdirectory(experiments)
add_subdirectory(campaign)
add_subdirectory(app)

if(FTSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(FTSIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
