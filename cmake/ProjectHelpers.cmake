# Declarative helpers so each component's CMakeLists lists only what it is made of.
# Warnings are set per target (never globally); SEAT_WERROR turns them into errors (CI).

option(SEAT_WERROR "Treat compiler warnings as errors" OFF)
option(SEAT_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

function(seat_apply_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
  if(SEAT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# seat_add_library(NAME SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Public headers live in <component>/include/<NAME>/.
function(seat_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  add_library(seat::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(${name} PUBLIC cxx_std_20)
  seat_apply_warnings(${name})
endfunction()

# seat_add_executable(NAME SOURCES ... [DEPS ...] [COMPONENT C])
# Every executable links seat_version (common/version.hpp: its --version). COMPONENT installs it
# into bin/ as part of that package (packaging/CMakeLists.txt lists them); without it the
# executable is for this build tree only (test helpers, benchmarks).
function(seat_add_executable name)
  cmake_parse_arguments(ARG "" "COMPONENT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} seat_version)
  seat_apply_warnings(${name})
  if(ARG_COMPONENT)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${ARG_COMPONENT})
    set_property(GLOBAL APPEND PROPERTY SEAT_PACKAGED_EXECUTABLES ${name})
  endif()
endfunction()

# seat_add_tests(): a part's tests sit beside it in tests/; built when SEAT_BUILD_TESTS is on.
macro(seat_add_tests)
  if(SEAT_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
endmacro()

# seat_add_test(NAME SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT S] [PREFIX P])
# (default 120 s per test case). PREFIX starts every ctest name, e.g. "pki." so that
# `ctest -R pki` selects a part's tests. Every test links the shared test support
# (tests/support/test_support/*.hpp). Labels:
#   unit         pure, no processes or sockets; seconds
#   integration  real child processes, pseudo-terminals, files, sockets; no DDS
#   dds          DDS participants on loopback
#   cabin        the whole simulated cabin as processes; minutes
#   security     attacks on a real secured cabin, each first shown working on an insecure one
#   hosts        real Linux network namespaces (the cabin's hosts); needs root
#   fleet        the ground side on a real PostgreSQL server each test starts and stops
#   threaded     code under test runs several threads (also run under TSan)
#   packaging    the Debian packages made from this tree: contents, lintian, units, installed
#                binaries (tests/packaging/; dpkg-dev, lintian, systemd)
#   panel        cabin-panel's page in a real headless browser (Debian's chromium)
# Each label L has a build target tests-L that builds its tests and the processes they start,
# so CI and scripts/test.sh build only what they run.
function(seat_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT;PREFIX" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} seat_test_support GTest::gtest GTest::gmock
                                        GTest::gtest_main)
  seat_apply_warnings(${name})
  # gtest_discover_tests passes one label only (its PROPERTIES lose a list's separators), so
  # "threaded" is kept apart: such tests are listed in <build>/threaded-tests.txt, which
  # scripts/test.sh runs under ThreadSanitizer.
  set(labels ${ARG_LABELS})
  list(REMOVE_ITEM labels threaded)
  list(LENGTH labels count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "seat_add_test(${name}): one of unit, integration, dds, cabin, security, hosts, fleet, packaging, panel (+ threaded)")
  endif()
  set(prefix)
  if(ARG_PREFIX)
    set(prefix TEST_PREFIX ${ARG_PREFIX})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 ${prefix}
                       PROPERTIES LABELS ${labels} TIMEOUT ${ARG_TIMEOUT})
  if("threaded" IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY SEAT_THREADED_TESTS $<TARGET_FILE:${name}>)
  endif()
  seat_test_needs("${ARG_LABELS}" ${name})
endfunction()

# seat_test_needs(LABELS TARGET...): the tests of these labels need these targets built (a test
# added with add_test that runs a tool, or the processes a test starts).
function(seat_test_needs labels)
  foreach(label IN LISTS labels)
    set_property(GLOBAL APPEND PROPERTY SEAT_TESTS_NEED_${label} ${ARGN})
  endforeach()
endfunction()

# seat_add_label_targets(): one target tests-<label> per label; called once, after every test.
function(seat_add_label_targets)
  foreach(label unit integration dds cabin security hosts fleet packaging panel threaded fuzz)
    get_property(targets GLOBAL PROPERTY SEAT_TESTS_NEED_${label})
    add_custom_target(tests-${label})
    if(targets)
      add_dependencies(tests-${label} ${targets})
    endif()
  endforeach()
  get_property(threaded GLOBAL PROPERTY SEAT_THREADED_TESTS)
  list(JOIN threaded "\n" threaded_lines)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/threaded-tests.txt CONTENT "${threaded_lines}\n")
endfunction()

# seat_add_benchmark(NAME SOURCES ... [DEPS ...])
function(seat_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  seat_apply_warnings(${name})
endfunction()

# seat_add_fuzzer(NAME SOURCES ... [DEPS ...] [CORPUS DIR]): a libFuzzer target plus a ctest
# entry that runs it for a fixed budget of inputs with a fixed seed, label "fuzz". New inputs go to
# a scratch corpus in the build tree, never into the seed corpus in the source tree.
# Each fuzzer's run under ctest (label fuzz): the fuzz stage, clean build included, stays within
# about 5 minutes on 2 cores (CONTRIBUTING.md "Fuzz targets").
set(SEAT_FUZZ_SECONDS 10 CACHE STRING "seconds each fuzzer runs under ctest")

function(seat_add_fuzzer name)
  cmake_parse_arguments(ARG "" "CORPUS" "SOURCES;DEPS" ${ARGN})
  if(NOT SEAT_BUILD_FUZZERS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  # Coverage for libFuzzer in the libraries it exercises, not in the whole build (cheaper).
  foreach(dep IN LISTS ARG_DEPS)
    target_compile_options(${dep} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/${name}-corpus)
  file(MAKE_DIRECTORY ${scratch})
  add_test(NAME ${name}.budget
           COMMAND ${name} -seed=1 -max_total_time=${SEAT_FUZZ_SECONDS} -max_len=12288 ${scratch} ${ARG_CORPUS})
  set_tests_properties(${name}.budget PROPERTIES LABELS fuzz TIMEOUT 300)
  seat_test_needs(fuzz ${name})
endfunction()
