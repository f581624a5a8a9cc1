seat_add_test(fleet_core_test
  SOURCES
    content_test.cpp
    ingest_plan_test.cpp
    profile_merge_test.cpp
    sync_test.cpp
  DEPS fleet_core
  LABELS unit
  PREFIX fleet.)

# Each test starts a PostgreSQL server of its own (about 2 s) and stops it by its PID.
seat_add_test(fleet_db_test
  SOURCES
    ingest_test.cpp
    concurrency_test.cpp
    migration_test.cpp
    connect_test.cpp
  DEPS fleet_pg fleet_local_postgres
  LABELS fleet
  TIMEOUT 180
  PREFIX fleet.)
