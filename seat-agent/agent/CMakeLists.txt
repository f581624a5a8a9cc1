# seat_agent_config: the agent's validated configuration (agent_config.hpp). Its own library so
# that what reads the file (the fuzz build among them) needs none of SeatAgent's pipeline or the
# maintenance procedures.
seat_add_library(seat_agent_config
  SOURCES src/agent_config.cpp
  DEPS seat_sensing seat_control seat_safety seat_maintenance_options firmware_bridge_codec mat
       seat_common
  PRIVATE_DEPS seat_recording nlohmann_json::nlohmann_json)

# seat_agent_core: the pure app layer. SeatAgent takes a frame and the time and returns the
# command bytes (frame -> pipeline -> metrics -> controller -> supervisor). No I/O: the runtime
# feeds it.
seat_add_library(seat_agent_core
  SOURCES src/agent.cpp
  DEPS seat_agent_config seat_sensing seat_control seat_safety seat_maintenance
       firmware_bridge_codec mat seat_common
  PRIVATE_DEPS seat_recording nlohmann_json::nlohmann_json)

seat_add_tests()
