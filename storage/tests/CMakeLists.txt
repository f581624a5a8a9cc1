# The reader probe is a second process that reads the hub's database while the test writes it,
# the way cabin-ctl does.
seat_add_executable(storage_reader_probe
  SOURCES reader_probe_main.cpp
  DEPS seat_storage)

seat_add_test(storage_test
  SOURCES
    database_test.cpp
    migration_test.cpp
    cabin_store_test.cpp
    concurrency_test.cpp
    time_text_test.cpp
  DEPS seat_storage nlohmann_json::nlohmann_json
  LABELS unit threaded)
target_compile_definitions(storage_test PRIVATE
  STORAGE_READER_PROBE="$<TARGET_FILE:storage_reader_probe>")
add_dependencies(storage_test storage_reader_probe)
