# seat_cabin_link: the seat's side of the cabin. The CabinLink interface (agent_cabin_link.hpp),
# the DDS link to the cabin hub (cabin_dds), the local control socket and status file, and the
# control protocol as JSON. Adapters: they turn messages into calls on SeatAgent and back.
find_package(spdlog REQUIRED)
seat_add_library(seat_cabin_link
  SOURCES
    src/agent_dds_link.cpp
    src/agent_json.cpp
    src/agent_local_link.cpp
    src/dds_calibration.cpp
    src/dds_commands.cpp
    src/dds_idl.cpp
    src/dds_lockout.cpp
    src/dds_outbox.cpp
    src/dds_status.cpp
  DEPS seat_agent_core seat_recording seat_common nlohmann_json::nlohmann_json Boost::headers
       Threads::Threads
  PRIVATE_DEPS spdlog::spdlog cabin_dds)

seat_add_tests()
