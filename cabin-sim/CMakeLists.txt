# cabin-sim: the simulated cabin, end to end (docs/cabin-sim.md).
#   cabin_sim_hosts the hosts as Linux network namespaces: the commands, and running them
#   cabin_sim_core  pure: cabin scenarios, the seated population, board event timelines and the
#                   checks on them, order statistics, the parts of a lockout acknowledgement
#   cabin_sim_run   the director: the processes (hub, agents, board simulators) and why one died,
#                   the flight, the lockout benchmark, CPU and memory, the hub's database and the
#                   report (src/cabin.hpp says which file does what); the executable below is its
#                   command line

seat_add_library(cabin_sim_core
  SOURCES
    src/ack_path.cpp
    src/board_events.cpp
    src/population.cpp
    src/flight_scenario.cpp
    src/stats.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json seat_common)

# The cabin's hosts as network namespaces (an adapter over `ip` and `nft`).
seat_add_library(cabin_sim_hosts
  SOURCES src/hosts.cpp)

seat_add_library(cabin_sim_run
  SOURCES
    src/agent_logs.cpp
    src/cabin.cpp
    src/cabin_processes.cpp
    src/database_report.cpp
    src/flight_director.cpp
    src/lockout_watch.cpp
    src/panel.cpp
    src/process.cpp
    src/report.cpp
    src/report_parts.cpp
    src/report_seats.cpp
    src/resources.cpp
    src/run_support.cpp
    src/toggle_bench.cpp
    src/network_faults.cpp
  DEPS cabin_sim_core cabin_sim_hosts nlohmann_json::nlohmann_json
  PRIVATE_DEPS cabin_hub_control cabin_proto seat_storage seat_common)

# The default scenario is compiled in, so `cabin-sim` runs on a fresh clone with no files.
set(CABIN_SIM_SCENARIO_DIR ${PROJECT_SOURCE_DIR}/config/cabin-scenarios)
file(READ ${CABIN_SIM_SCENARIO_DIR}/normal-flight.scn CABIN_SIM_DEFAULT_SCENARIO)
configure_file(src/default_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario.hpp
               @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CABIN_SIM_SCENARIO_DIR}/normal-flight.scn)

seat_add_executable(cabin-sim
  SOURCES tools/cabin_sim_main.cpp
  DEPS cabin_sim_run seat_common CLI11::CLI11
  COMPONENT tools)
target_include_directories(cabin-sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Where the other processes are (the defaults; --bin-dir overrides): in this build tree, or in
# a package build where the packages install them.
if(SEAT_INSTALLED_PATHS)
  set(bin ${CMAKE_INSTALL_FULL_BINDIR})
  set(CABIN_SIM_PROGRAMS
    CABIN_SIM_HUB="${bin}/cabin-hub" CABIN_SIM_AGENT="${bin}/seat-agent"
    CABIN_SIM_BOARD="${bin}/seat-board-sim" CABIN_SIM_PKI="${bin}/cabin-pki"
    CABIN_SIM_DISCOVERY_SERVER="${bin}/cabin-discovery-server" CABIN_SIM_PANEL="${bin}/cabin-panel"
    CABIN_SIM_SCENARIO_DIR="${SEAT_FULL_DATA_DIR}/cabin-scenarios")
else()
  set(CABIN_SIM_PROGRAMS
    CABIN_SIM_HUB="$<TARGET_FILE:cabin-hub>" CABIN_SIM_AGENT="$<TARGET_FILE:seat-agent>"
    CABIN_SIM_BOARD="$<TARGET_FILE:seat-board-sim>" CABIN_SIM_PKI="$<TARGET_FILE:cabin-pki>"
    CABIN_SIM_DISCOVERY_SERVER="$<TARGET_FILE:cabin-discovery-server>"
    CABIN_SIM_PANEL="$<TARGET_FILE:cabin-panel>"
    CABIN_SIM_SCENARIO_DIR="${CABIN_SIM_SCENARIO_DIR}")
endif()
target_compile_definitions(cabin-sim PRIVATE ${CABIN_SIM_PROGRAMS}
  CABIN_SIM_DDS_PROFILES="${SEAT_DDS_PROFILES}")
install(DIRECTORY ${CABIN_SIM_SCENARIO_DIR}/ DESTINATION ${SEAT_DATA_DIR}/cabin-scenarios
        COMPONENT tools)
add_dependencies(cabin-sim cabin-hub seat-agent seat-board-sim cabin-pki cabin-discovery-server
                 cabin-panel)

# Many light seats in one process: the hub and the network at widebody sizes (docs/cabin-sim.md).
seat_add_executable(cabin-seat-swarm
  SOURCES tools/seat_swarm_main.cpp
  DEPS cabin_dds seat_pki seat_common CLI11::CLI11 nlohmann_json::nlohmann_json
  COMPONENT tools)
target_compile_definitions(cabin-seat-swarm PRIVATE CABIN_SIM_DDS_PROFILES="${SEAT_DDS_PROFILES}")

seat_add_tests()
