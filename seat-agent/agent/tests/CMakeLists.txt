# SeatAgent as a pure unit (hand-made frames, fake clock).
seat_add_test(seat_agent_test
  SOURCES
    agent_test.cpp
    agent_sensor_faults_test.cpp
  DEPS seat_agent_core nlohmann_json::nlohmann_json
  LABELS unit)

# The agent's configuration: the file, its checks, the docs' reference.
seat_add_test(seat_agent_config_test
  SOURCES agent_config_test.cpp
  DEPS seat_agent_config nlohmann_json::nlohmann_json
  LABELS unit)
target_compile_definitions(seat_agent_config_test PRIVATE SEAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# SeatAgent running the maintenance procedures (pure, simulated time, sim::CalibrationRig frames).
seat_add_test(seat_agent_maintenance_test
  SOURCES agent_maintenance_test.cpp
  DEPS seat_agent_core seat_physics nlohmann_json::nlohmann_json
  LABELS unit)
