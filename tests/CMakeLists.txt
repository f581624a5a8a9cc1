# The suites that cross parts: the seat-agent's and the hub's processes, the cabin as a whole,
# the Debian packages, and the fuzzers. Each part's own tests sit beside it (<part>/tests/).

# Shared by every test (seat_add_test links it): child processes, DDS domain ids.
add_library(seat_test_support INTERFACE)
target_include_directories(seat_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

if(SEAT_BUILD_TESTS)
  seat_add_test(test_support_test
    SOURCES support/tests/child_process_test.cpp
    LABELS integration)
  add_subdirectory(seat-agent)
  add_subdirectory(cabin-hub)
  add_subdirectory(cabin-sim)
  add_subdirectory(security)
  add_subdirectory(packaging)
endif()
if(SEAT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
