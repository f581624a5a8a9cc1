# cabin-sim: its pure parts as units (scenarios, population, board event timelines, statistics),
# and the whole cabin as processes on the shipped scenarios (label `cabin`, issue 7 item 3).
seat_add_test(cabin_sim_core_test
  SOURCES cabin_sim_core_test.cpp
  DEPS cabin_sim_core
  LABELS unit)

seat_add_test(cabin_test
  SOURCES cabin_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS cabin
  TIMEOUT 400)
target_compile_definitions(cabin_test PRIVATE
  CABIN_SIM="$<TARGET_FILE:cabin-sim>"
  CABIN_SCENARIOS="${PROJECT_SOURCE_DIR}/config/cabin-scenarios")
add_dependencies(cabin_test cabin-sim)
target_compile_definitions(cabin_sim_core_test PRIVATE
  CABIN_SCENARIOS="${PROJECT_SOURCE_DIR}/config/cabin-scenarios")

# Real child processes and what the kernel says of their scheduling.
seat_add_test(cabin_process_test
  SOURCES process_test.cpp
  DEPS cabin_sim_run
  LABELS integration)
