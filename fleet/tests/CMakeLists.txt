seat_add_test(fleet_core_test
  SOURCES
    content_test.cpp
    ingest_plan_test.cpp
    profile_merge_test.cpp
    sync_test.cpp
    batch_json_test.cpp
    sync_planner_test.cpp
    report_table_test.cpp
    profiles_json_test.cpp
    erasure_plan_test.cpp
    retention_test.cpp
    unit_calibrations_test.cpp
    flight_contribution_test.cpp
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

# The gate link end to end: fleet-server processes (mutual TLS) on a PostgreSQL of each test's
# own, the uplink through a proxy that cuts the link.
seat_add_test(fleet_gate_test
  SOURCES gate_link_test.cpp
  DEPS fleet_https fleet_pg fleet_local_postgres fleet_uplink seat_pki seat_common
       nlohmann_json::nlohmann_json
  LABELS fleet
  TIMEOUT 300
  PREFIX fleet.)
target_compile_definitions(fleet_gate_test PRIVATE FLEET_SERVER="$<TARGET_FILE:fleet-server>")
seat_test_needs(fleet fleet-server)

# gate-sync beside a hub's SQLite file, against fleet-server; a cabin-hub process where what
# comes down goes through the hub.
seat_add_test(fleet_gate_sync_test
  SOURCES gate_sync_test.cpp
  DEPS fleet_core fleet_pg fleet_local_postgres seat_storage seat_pki seat_common cabin_proto
       nlohmann_json::nlohmann_json
  LABELS fleet
  TIMEOUT 300
  PREFIX fleet.)
target_compile_definitions(fleet_gate_sync_test PRIVATE FLEET_SERVER="$<TARGET_FILE:fleet-server>"
  GATE_SYNC="$<TARGET_FILE:gate-sync>" CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_CTL="$<TARGET_FILE:cabin-ctl>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
seat_test_needs(fleet fleet-server gate-sync cabin-hub cabin-ctl)

# fleet-ctl's queries as the maintenance organisation runs them, on a database of the test's own.
seat_add_test(fleet_ctl_test
  SOURCES fleet_ctl_test.cpp
  DEPS fleet_pg fleet_local_postgres nlohmann_json::nlohmann_json
  LABELS fleet
  TIMEOUT 180
  PREFIX fleet.)
target_compile_definitions(fleet_ctl_test PRIVATE FLEET_CTL="$<TARGET_FILE:fleet-ctl>")
seat_test_needs(fleet fleet-ctl)
