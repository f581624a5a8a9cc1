# cabin-sim's own parts: the pure core as units (flight scenarios, population, board event
# timelines, statistics) and its process handling against real child processes.
seat_add_test(cabin_sim_core_test
  SOURCES cabin_sim_core_test.cpp
  DEPS cabin_sim_core
  LABELS unit)
target_compile_definitions(cabin_sim_core_test PRIVATE
  CABIN_SCENARIOS="${PROJECT_SOURCE_DIR}/config/cabin-scenarios")

# Real child processes and what the kernel says of their scheduling.
seat_add_test(cabin_process_test
  SOURCES process_test.cpp
  DEPS cabin_sim_run seat_common
  LABELS integration threaded)

# The cabin's hosts as network namespaces: the commands (units) and real namespaces (root).
seat_add_test(hosts_commands_test
  SOURCES hosts_commands_test.cpp
  DEPS cabin_sim_hosts
  LABELS unit)
seat_add_test(hosts_test
  SOURCES hosts_test.cpp
  DEPS cabin_sim_hosts
  LABELS hosts)

# cabin-seat-swarm against a real cabin-hub: whom a light seat's discovery knows, hub_peers
# against simple.
seat_add_test(seat_swarm_test
  SOURCES seat_swarm_test.cpp
  DEPS cabin_dds nlohmann_json::nlohmann_json
  LABELS dds)
target_compile_definitions(seat_swarm_test PRIVATE
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_SEAT_SWARM="$<TARGET_FILE:cabin-seat-swarm>"
  DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(seat_swarm_test cabin-hub cabin-seat-swarm)
