# seat_common: the few helpers every part needs, in one place: whole files read and written
# atomically, numbers parsed from text, the JSON field checks of the project's file formats, a
# child process's end in words, and the parameter table that declares each configuration key.
seat_add_library(seat_common
  SOURCES
    src/config_table.cpp
    src/exit_status.cpp
    src/files.cpp
    src/local_control.cpp
    src/numbers.cpp
  DEPS nlohmann_json::nlohmann_json)

seat_add_tests()
