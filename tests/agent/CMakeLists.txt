# seat-agent process tests: SeatAgent as a pure unit (hand-made frames, fake clock), its
# configuration, and the seat-agent / seat-agent-ctl processes against seat-board-sim on a pty.
seat_add_test(seat_agent_test
  SOURCES
    agent_test.cpp
    agent_config_test.cpp
  DEPS seat_agent_core nlohmann_json::nlohmann_json
  LABELS unit)
target_compile_definitions(seat_agent_test PRIVATE SEAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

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
