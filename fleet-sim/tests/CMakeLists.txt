seat_add_test(fleet_sim_core_test
  SOURCES rotation_test.cpp
  DEPS fleet_sim_core
  LABELS unit
  PREFIX fleet_sim.)

# The whole fleet: a PostgreSQL of its own, fleet-server, two cabins of two seats flying two legs
# (about 5 minutes).
seat_add_test(fleet_sim_test
  SOURCES fleet_sim_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS fleet
  TIMEOUT 1200
  PREFIX fleet_sim.)
target_compile_definitions(fleet_sim_test PRIVATE FLEET_SIM="$<TARGET_FILE:fleet-sim>")
add_dependencies(fleet_sim_test fleet-sim)
