# seat-agent: sensing (issue 4), control and safety (issue 5), the seat-agent process.
#   seat_sensing    pure: raw board frame -> pressure map -> metrics; calibration sets (values)
#   seat_recording  file adapters: recordings (JSON Lines), CSV grids, calibration files
#   safety/         seat_safety, the supervisor with the last word over every command

add_subdirectory(safety)

# seat_control: ALAS, the set-point search and the air-spring pressure loop (pure).
seat_add_library(seat_control
  SOURCES src/lumbar_controller.cpp
  DEPS seat_sensing seat_safety)

seat_add_library(seat_sensing
  SOURCES
    src/calibration_set.cpp
    src/grid_mat.cpp
    src/metrics.cpp
    src/pchip.cpp
    src/pressure_map.cpp
    src/pressure_pipeline.cpp
    src/pressure_surface.cpp
    src/sensing_config.cpp
  DEPS mat firmware_bridge_codec
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# seat_maintenance: the mat's maintenance procedures (pure; docs/sensing.md "Maintenance").
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
seat_add_library(seat_maintenance
  SOURCES src/maintenance.cpp
  DEPS seat_sensing firmware_bridge_codec mat
  PRIVATE_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen)

seat_add_library(seat_recording
  SOURCES
    src/csv_grid.cpp
    src/files.cpp
    src/recording.cpp
  DEPS seat_sensing
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# The seat-agent process (issue 5, item 4; docs/seat-agent.md).
#   seat_agent_core  pure app layer: SeatAgent (frame -> pipeline -> metrics -> controller ->
#                    supervisor -> command bytes) and the validated configuration
#   seat_agent_io    the adapters: Asio runtime (serial link, timers, signals), the local cabin
#                    link (control socket, status file), the DDS link to the cabin hub
#                    (agent_dds_link.hpp, cabin_dds), JSON status/protocol, spdlog logs
#   seat-agent       the daemon, one per seat; seat-agent-ctl its control client
find_package(spdlog REQUIRED)

seat_add_library(seat_agent_core
  SOURCES
    src/agent.cpp
    src/agent_config.cpp
  DEPS seat_sensing seat_control seat_safety seat_maintenance firmware_bridge_codec mat
  PRIVATE_DEPS seat_recording nlohmann_json::nlohmann_json)

seat_add_library(seat_agent_io
  SOURCES
    src/agent_dds_link.cpp
    src/agent_json.cpp
    src/agent_local_link.cpp
    src/agent_log.cpp
    src/agent_runtime.cpp
    src/rig_port.cpp
  DEPS seat_agent_core seat_recording firmware_bridge_serial nlohmann_json::nlohmann_json
  PRIVATE_DEPS spdlog::spdlog cabin_dds)

seat_add_executable(seat-agent
  SOURCES tools/seat_agent_main.cpp
  DEPS seat_agent_io CLI11::CLI11)

seat_add_executable(seat-agent-ctl
  SOURCES tools/seat_agent_ctl_main.cpp
  DEPS CLI11::CLI11 nlohmann_json::nlohmann_json)
