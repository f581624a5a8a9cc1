seat_add_benchmark(decode_bench
  SOURCES decode_bench.cpp
  DEPS firmware_bridge_codec)

seat_add_benchmark(sensing_bench
  SOURCES sensing_bench.cpp
  DEPS seat_sensing)

seat_add_benchmark(sim_bench
  SOURCES sim_bench.cpp
  DEPS seat_physics)

seat_add_benchmark(storage_bench
  SOURCES storage_bench.cpp
  DEPS seat_storage)

seat_add_benchmark(fleet_ingest_bench
  SOURCES fleet_ingest_bench.cpp
  DEPS fleet_pg fleet_local_postgres)

# cabin-panel before a real hub and seats, with N live clients (docs/benchmarks.md).
find_package(OpenSSL 3 REQUIRED)
seat_add_benchmark(panel_stream_bench
  SOURCES panel_stream_bench.cpp
  DEPS Boost::boost OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json Threads::Threads
       seat_test_support)
target_include_directories(panel_stream_bench PRIVATE ${PROJECT_SOURCE_DIR}/cabin-panel/tests)
target_compile_definitions(panel_stream_bench PRIVATE
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_FAKE_SEAT="$<TARGET_FILE:cabin-fake-seat>"
  CABIN_PANEL="$<TARGET_FILE:cabin-panel>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(panel_stream_bench cabin-hub cabin-fake-seat cabin-panel)

# The gate link end to end; starts fleet-server and gate-sync from this build tree.
seat_add_executable(gate_link_bench
  SOURCES gate_link_bench.cpp
  DEPS fleet_uplink fleet_pg fleet_local_postgres seat_storage seat_pki seat_common
       CLI11::CLI11 Threads::Threads)
# test_support's header-only ChildProcess, also in builds without tests (the release preset).
target_include_directories(gate_link_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(gate_link_bench PRIVATE FLEET_SERVER="$<TARGET_FILE:fleet-server>"
                                                   GATE_SYNC="$<TARGET_FILE:gate-sync>")
add_dependencies(gate_link_bench fleet-server gate-sync)

# The crew's view of a lockout, hub to the page's DOM in chromium, beside N real seats streaming
# their maps to the panel (docs/benchmarks.md "The crew panel").
seat_add_benchmark(panel_live_bench
  SOURCES panel_live_bench.cpp
  DEPS Boost::boost OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json Threads::Threads
       seat_test_support cabin_hub_control)
target_include_directories(panel_live_bench PRIVATE ${PROJECT_SOURCE_DIR}/cabin-panel/tests)
target_compile_definitions(panel_live_bench PRIVATE
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_PANEL="$<TARGET_FILE:cabin-panel>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(panel_live_bench cabin-hub cabin-panel seat-agent seat-board-sim)
