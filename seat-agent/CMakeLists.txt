# seat-agent: one process per seat computer. One folder per library, in data-flow order:
#   sensing        pure: raw board frame -> pressure map -> metrics; calibration sets (values)
#   control        pure: ALAS, the set-point search and the air-spring pressure loop
#   safety         pure: the supervisor with the last word over every actuator command
#   maintenance    pure: the mat's maintenance procedures (docs/sensing.md "Maintenance")
#   recording      file adapters: recordings (JSON Lines), CSV grids, calibration files
#   agent          pure app layer: SeatAgent (frame -> pipeline -> metrics -> controller ->
#                  supervisor -> command bytes) and its validated configuration
#   cabin-link     the seat's side of the cabin: the DDS link to the hub, the local control
#                  socket and status file, the control protocol as JSON
#   agent-runtime  the Asio event loop (serial link, timers, signals), logs, the rig port
#   tools          seat-agent, the daemon; seat-agent-ctl, its control client
add_subdirectory(sensing)
add_subdirectory(control)
add_subdirectory(safety)
add_subdirectory(maintenance)
add_subdirectory(recording)
add_subdirectory(agent)
add_subdirectory(cabin-link)
add_subdirectory(agent-runtime)

seat_add_executable(seat-agent
  SOURCES tools/seat_agent_main.cpp
  DEPS seat_agent_runtime cabin_dds CLI11::CLI11
  COMPONENT seat)

seat_add_executable(seat-agent-ctl
  SOURCES tools/seat_agent_ctl_main.cpp
  DEPS seat_common CLI11::CLI11 nlohmann_json::nlohmann_json
  COMPONENT seat)
