# The seat-agent and seat-agent-ctl processes against seat-board-sim on a pty, and with the
# real cabin-hub on loopback DDS: the suites that cross the seat's parts.
seat_add_test(seat_agent_process_test
  SOURCES agent_process_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(seat_agent_process_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  SEAT_AGENT_CTL="$<TARGET_FILE:seat-agent-ctl>"
  SEAT_LINK="$<TARGET_FILE:seat-link>")
add_dependencies(seat_agent_process_test seat-board-sim seat-agent seat-agent-ctl seat-link)

# seat-agent against the physics-backed seat-board-sim over a pty, through a wire tap that
# time-stamps frames and commands: closed loop in both protocols and each safety rule.
seat_add_test(agent_sim_test
  SOURCES agent_sim_test.cpp
  DEPS firmware_bridge_codec nlohmann_json::nlohmann_json Threads::Threads
  LABELS integration)
target_compile_definitions(agent_sim_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>")
add_dependencies(agent_sim_test seat-board-sim seat-agent)

# Real seat-agents (each on its own seat-board-sim) and the real cabin-hub on loopback DDS,
# cabin-ctl as the crew. Each test on its own domain id.
seat_add_test(seat_agent_dds_test
  SOURCES agent_dds_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS dds)
target_compile_definitions(seat_agent_dds_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_CTL="$<TARGET_FILE:cabin-ctl>"
  CABIN_PKI="$<TARGET_FILE:cabin-pki>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(seat_agent_dds_test seat-board-sim seat-agent cabin-hub cabin-ctl cabin-pki)

# Maintenance through the processes: seat-board-sim --rig-pty + seat-agent + seat-agent-ctl.
seat_add_test(seat_agent_maintenance_process_test
  SOURCES agent_maintenance_process_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(seat_agent_maintenance_process_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>"
  SEAT_AGENT_CTL="$<TARGET_FILE:seat-agent-ctl>")
add_dependencies(seat_agent_maintenance_process_test seat-board-sim seat-agent seat-agent-ctl)

# seat-agent under the notify protocol (systemd's Type=notify, WatchdogSec): the test binds the
# notify socket, seat-board-sim is the seat's boards.
seat_add_test(seat_agent_notify_process_test
  SOURCES agent_notify_process_test.cpp
  LABELS integration)
target_compile_definitions(seat_agent_notify_process_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>"
  SEAT_AGENT="$<TARGET_FILE:seat-agent>")
add_dependencies(seat_agent_notify_process_test seat-board-sim seat-agent)
