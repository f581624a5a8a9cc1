# fleet-sim: the fleet's main job (docs/fleet.md "fleet-sim").
#   fleet_sim_core  pure: the rotation (who flies which aircraft, which unit moves)
#   fleet_sim_run   the run: the ground (PostgreSQL, fleet-server), the cabins (cabin-sim), the
#                   gates (cabin-hub, cabin-ctl, gate-sync through a cutting link), the report
seat_add_library(fleet_sim_core
  SOURCES src/rotation.cpp)

seat_add_library(fleet_sim_run
  SOURCES src/fleet_run.cpp
  DEPS fleet_sim_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS cabin_sim_run fleet_core fleet_pg fleet_local_postgres seat_pki seat_storage
               seat_common Threads::Threads)

# A developer's tool, run from the build tree: not packaged.
seat_add_executable(fleet-sim
  SOURCES tools/fleet_sim_main.cpp
  DEPS fleet_sim_run seat_common CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(fleet-sim PRIVATE
  FLEET_SIM_CABIN_SIM="$<TARGET_FILE:cabin-sim>" FLEET_SIM_CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  FLEET_SIM_CABIN_CTL="$<TARGET_FILE:cabin-ctl>" FLEET_SIM_GATE_SYNC="$<TARGET_FILE:gate-sync>"
  FLEET_SIM_FLEET_SERVER="$<TARGET_FILE:fleet-server>"
  FLEET_SIM_DDS_PROFILES="${SEAT_DDS_PROFILES}"
  FLEET_SIM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/config/cabin-scenarios")
add_dependencies(fleet-sim cabin-sim cabin-hub cabin-ctl gate-sync fleet-server)

seat_add_tests()
