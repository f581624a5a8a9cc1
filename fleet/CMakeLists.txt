# fleet: the ground side. What every aircraft's cabin hub sends (maintenance records,
# calibration sets, findings, audit rows, passengers' per-flight profile contributions, seat
# units' installations) stored exactly once in PostgreSQL, and passengers' profiles merged from
# their flights. docs/fleet.md.
#   fleet_core            pure: the items, their canonical content and hash, the exactly-once
#                         verdicts, sync bookkeeping, the profile merge
#   fleet_pg              the adapter: libpq, the schema's migrations, FleetStore
#   fleet_local_postgres  a throwaway PostgreSQL server for tests and benchmarks
#   fleet_https           generic HTTPS server and client adapters (Beast, OpenSSL, mutual TLS)
#   fleet_uplink          the aircraft's end: batches kept in a state file until confirmed
#   fleet_cabin_reader    what the hub stored since the uplink's marks, from its SQLite file
#   fleet_hub_link        what comes down handed to the hub through its control socket
#   gate-sync             the aircraft's end of the gate link, a process beside cabin-hub
#   fleet_ground          the fleet server's requests over FleetStore (GroundService, StorePool)
#   fleet-server          the ground end of the gate link
#   fleet-ctl             the maintenance organisation's queries (FleetQueries, ReportTable)
find_package(PostgreSQL REQUIRED)
find_package(OpenSSL 3 REQUIRED)

seat_add_library(fleet_core
  SOURCES
    src/result.cpp
    src/content.cpp
    src/ingest_plan.cpp
    src/sync.cpp
    src/profile_merge.cpp
    src/batch_json.cpp
    src/sync_planner.cpp
    src/report_table.cpp
    src/profiles_json.cpp
    src/erasure_plan.cpp
    src/retention.cpp
    src/unit_calibrations.cpp
    src/flight_contribution.cpp
  PRIVATE_DEPS seat_common nlohmann_json::nlohmann_json OpenSSL::Crypto)

seat_add_library(fleet_pg
  SOURCES
    src/pg.cpp
    src/schema.cpp
    src/fleet_store.cpp
    src/ingest.cpp
    src/fleet_queries.cpp
    src/erasure.cpp
    src/unit_calibration_query.cpp
  DEPS fleet_core
  PRIVATE_DEPS PostgreSQL::PostgreSQL nlohmann_json::nlohmann_json)

seat_add_library(fleet_local_postgres
  SOURCES src/local_postgres.cpp
  DEPS fleet_pg
  PRIVATE_DEPS PostgreSQL::PostgreSQL)

seat_add_library(fleet_https
  SOURCES
    src/tls_context.cpp
    src/https_server.cpp
    src/https_client.cpp
  DEPS fleet_core
  PRIVATE_DEPS Boost::headers OpenSSL::SSL OpenSSL::Crypto Threads::Threads)

seat_add_library(fleet_uplink
  SOURCES src/uplink.cpp
  DEPS fleet_https
  PRIVATE_DEPS seat_common)

seat_add_library(fleet_cabin_reader
  SOURCES src/cabin_reader.cpp
  DEPS fleet_core seat_storage
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

seat_add_library(fleet_hub_link
  SOURCES src/hub_link.cpp
  DEPS fleet_uplink fleet_cabin_reader
  PRIVATE_DEPS cabin_hub_control seat_common nlohmann_json::nlohmann_json)

seat_add_executable(gate-sync
  SOURCES tools/gate_sync_main.cpp
  DEPS fleet_uplink fleet_cabin_reader fleet_hub_link seat_common CLI11::CLI11
  COMPONENT cabin)

seat_add_library(fleet_ground
  SOURCES src/ground_service.cpp
  DEPS fleet_pg
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

seat_add_executable(fleet-server
  SOURCES tools/fleet_server_main.cpp
  DEPS fleet_ground fleet_https seat_common CLI11::CLI11 Threads::Threads
  COMPONENT ground)

seat_add_executable(fleet-ctl
  SOURCES tools/fleet_ctl_main.cpp
  DEPS fleet_pg seat_storage CLI11::CLI11
  COMPONENT ground)

seat_add_tests()
