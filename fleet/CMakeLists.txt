# fleet: the ground side. What every aircraft's cabin hub sends (maintenance records,
# calibration sets, findings, audit rows, passengers' per-flight profile contributions, seat
# units' installations) stored exactly once in PostgreSQL, and passengers' profiles merged from
# their flights. docs/fleet.md.
#   fleet_core            pure: the items, their canonical content and hash, the exactly-once
#                         verdicts, sync bookkeeping, the profile merge
#   fleet_pg              the adapter: libpq, the schema's migrations, FleetStore
#   fleet_local_postgres  a throwaway PostgreSQL server for tests and benchmarks
find_package(PostgreSQL REQUIRED)
find_package(OpenSSL 3 REQUIRED)

seat_add_library(fleet_core
  SOURCES
    src/result.cpp
    src/content.cpp
    src/ingest_plan.cpp
    src/sync.cpp
    src/profile_merge.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json OpenSSL::Crypto)

seat_add_library(fleet_pg
  SOURCES
    src/pg.cpp
    src/schema.cpp
    src/fleet_store.cpp
    src/ingest.cpp
  DEPS fleet_core
  PRIVATE_DEPS PostgreSQL::PostgreSQL nlohmann_json::nlohmann_json)

seat_add_library(fleet_local_postgres
  SOURCES src/local_postgres.cpp
  DEPS fleet_pg
  PRIVATE_DEPS PostgreSQL::PostgreSQL)

seat_add_tests()
