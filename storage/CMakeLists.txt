# storage: the cabin hub's SQLite database (seats, profiles, maintenance history, calibration
# sets, audit log) behind a thin RAII wrapper with errors as values. docs/storage.md.
find_package(SQLite3 REQUIRED)

seat_add_library(seat_storage
  SOURCES
    src/result.cpp
    src/database.cpp
    src/schema.cpp
    src/time_text.cpp
    src/cabin_store.cpp
  DEPS SQLite::SQLite3
  PRIVATE_DEPS seat_common nlohmann_json::nlohmann_json)

seat_add_tests()
