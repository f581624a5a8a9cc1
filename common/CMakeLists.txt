# seat_common: the few helpers every part needs, in one place: whole files read and written
# atomically, numbers parsed from text, the JSON field checks of the project's file formats, a
# child process's end in words, the parameter table that declares each configuration key,
# what a service tells the service manager (READY, the watchdog's keep-alives), and the
# seat unit's serial-number rule.
seat_add_library(seat_common
  SOURCES
    src/config_table.cpp
    src/exit_status.cpp
    src/files.cpp
    src/hex.cpp
    src/local_control.cpp
    src/numbers.cpp
    src/service_notify.cpp
    src/unit_serial.cpp
  DEPS nlohmann_json::nlohmann_json)

# seat_version: every executable's --version (seat_add_executable links it). The commit is read
# at each build, not at configure time, and the generated file changes only with the commit.
set(SEAT_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(seat_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SEAT_BUILD_INFO}
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/src/build_info.cpp.in
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/BuildCommit.cmake
  BYPRODUCTS ${SEAT_BUILD_INFO}
  VERBATIM)
seat_add_library(seat_version
  SOURCES src/version.cpp ${SEAT_BUILD_INFO}
  DEPS CLI11::CLI11)
add_dependencies(seat_version seat_build_commit)

seat_add_tests()
