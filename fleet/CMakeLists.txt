# fleet: the ground side. What every aircraft's cabin hub sends (maintenance records,
# calibration sets, findings, audit rows, passengers' per-flight profile contributions, seat
# units' installations) stored exactly once, and passengers' profiles merged from their flights.
# docs/fleet.md.
#   fleet_core  pure: the items, their canonical content and hash, the exactly-once verdicts,
#               sync bookkeeping, the profile merge
find_package(OpenSSL 3 REQUIRED)

seat_add_library(fleet_core
  SOURCES
    src/result.cpp
    src/content.cpp
    src/ingest_plan.cpp
    src/sync.cpp
    src/profile_merge.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json OpenSSL::Crypto)

seat_add_tests()
