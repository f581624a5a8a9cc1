# seat_agent_request: the control socket's requests read and screened (agent_request.hpp):
# parsed, then checked against the caller's permission and the request's deadline. Its own
# library so it is tested and fuzzed without the socket, the agent or DDS.
seat_add_library(seat_agent_request
  SOURCES src/agent_request.cpp
  DEPS seat_agent_config seat_common nlohmann_json::nlohmann_json)

# seat_dds_outbox: the DDS link's outbox file (src/dds_outbox.hpp), apart from the link for the
# same reason; its header is the link's own, in src/.
seat_add_library(seat_dds_outbox
  SOURCES src/dds_outbox.cpp
  DEPS seat_agent_config cabin_proto seat_common nlohmann_json::nlohmann_json)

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
    src/dds_status.cpp
  DEPS seat_agent_core seat_agent_request seat_recording seat_common nlohmann_json::nlohmann_json
       Boost::headers Threads::Threads
  PRIVATE_DEPS seat_dds_outbox spdlog::spdlog cabin_dds)

seat_add_tests()
