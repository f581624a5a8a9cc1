cmake_minimum_required(VERSION 3.25)
project(smart_seat VERSION 0.1.0 LANGUAGES CXX)

# Data flow, in build order: shared helpers (common) -> board bytes (firmware-bridge) -> the mat
# and the simulated boards (mat, sim) -> pressure map, metrics, set-point, command, safety
# (seat-agent) -> the engineer's bench (lab) -> the cabin's DDS Security files (pki) -> cabin
# (proto, storage, cabin-hub, cabin-sim, cabin-panel) -> the ground (fleet).
# Each part's tests sit beside it; tests/ holds the suites that cross parts.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(ProjectHelpers)

# Where the tools look for their data by default (the DDS profiles, cabin-sim's scenarios and
# programs): this source and build tree, or, for packages (scripts/package.sh), where the
# packages install them, so no installed binary points into a build machine's tree.
option(SEAT_INSTALLED_PATHS "Compile the installed data paths into the tools (packages)" OFF)
set(SEAT_DATA_DIR ${CMAKE_INSTALL_DATADIR}/smart-seat)
set(SEAT_FULL_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/smart-seat)
if(SEAT_INSTALLED_PATHS)
  set(SEAT_DDS_PROFILES ${SEAT_FULL_DATA_DIR}/cabin-dds.xml)
  # __FILE__ in library macros (OpenSSL's OPENSSL_free) would carry the build machine's paths
  # into the binaries: written relative to the tree, as dpkg-buildflags does for Debian's own.
  add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)
else()
  set(SEAT_DDS_PROFILES ${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml)
endif()

option(SEAT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SEAT_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)

find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

if(SEAT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SEAT_BUILD_TESTS OR SEAT_BUILD_FUZZERS)
  enable_testing()
endif()
if(SEAT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(common)
add_subdirectory(firmware-bridge)
add_subdirectory(mat)
add_subdirectory(sim)
add_subdirectory(seat-agent)
add_subdirectory(lab)
add_subdirectory(pki)
add_subdirectory(proto)
add_subdirectory(storage)
add_subdirectory(cabin-hub)
add_subdirectory(cabin-sim)
add_subdirectory(cabin-panel)
add_subdirectory(fleet)
add_subdirectory(fleet-sim)

if(SEAT_BUILD_TESTS OR SEAT_BUILD_FUZZERS)
  add_subdirectory(tests)
  seat_add_label_targets()
endif()
if(SEAT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
# Install layout, systemd units and the Debian packages (CPack): docs/deployment.md.
add_subdirectory(packaging)
