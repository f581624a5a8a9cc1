# seat_agent_core: the pure app layer. SeatAgent takes a frame and the time and returns the
# command bytes (frame -> pipeline -> metrics -> controller -> supervisor); the validated
# configuration. No I/O: the runtime feeds it.
seat_add_library(seat_agent_core
  SOURCES
    src/agent.cpp
    src/agent_config.cpp
  DEPS seat_sensing seat_control seat_safety seat_maintenance firmware_bridge_codec mat seat_common
  PRIVATE_DEPS seat_recording nlohmann_json::nlohmann_json)

seat_add_tests()
