# seat_agent_runtime: the one loop of the seat process (Boost.Asio: serial link, control tick,
# signals) that feeds SeatAgent and its cabin links; spdlog logs; the calibration rig's port.
find_package(spdlog REQUIRED)
seat_add_library(seat_agent_runtime
  SOURCES
    src/agent_log.cpp
    src/agent_runtime.cpp
    src/rig_port.cpp
  DEPS seat_agent_core seat_cabin_link seat_recording firmware_bridge_serial
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS spdlog::spdlog)
