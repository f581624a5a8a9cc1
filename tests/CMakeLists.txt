# GoogleTest suites, one folder per component; fuzz targets in fuzz/.
# The fuzz preset builds only the fuzz targets (with clang and sanitizers).
if(SEAT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
  return()
endif()

add_subdirectory(firmware-bridge)
add_subdirectory(mat)
add_subdirectory(sim)
add_subdirectory(safety)
add_subdirectory(control)
add_subdirectory(seat-agent)
add_subdirectory(agent)
add_subdirectory(proto)
add_subdirectory(storage)
add_subdirectory(cabin-hub)
add_subdirectory(cabin-sim)
