# cabin_hub_inputs: what the hub reads from outside, checked without a Hub, a database or DDS:
# its JSON configuration, its flight-state file, the control socket's requests, and the Reply a
# request gets. Its own library so the fuzz build compiles these files and not the service.
seat_add_library(cabin_hub_inputs
  SOURCES
    src/hub_config.cpp
    src/hub_control_request.cpp
    src/hub_flight_state.cpp
    src/hub_reply.cpp
  DEPS cabin_hub_core cabin_proto seat_common nlohmann_json::nlohmann_json)

# cabin_hub_service: hub-core + the cabin's messages + the database, driven by values and a
# clock; no DDS, no sockets. The Hub's member functions are split by job, one source file each;
# src/internal/ holds what those files share.
seat_add_library(cabin_hub_service
  SOURCES
    src/hub_alarms.cpp
    src/hub_cabin_state.cpp
    src/hub_commands.cpp
    src/hub_control.cpp
    src/hub_names.cpp
    src/hub_phases.cpp
    src/hub_pressure.cpp
    src/hub_profiles.cpp
    src/hub_records.cpp
    src/hub_seats.cpp
    src/hub_service.cpp
    src/hub_status.cpp
    src/hub_units.cpp
    src/hub_write_queue.cpp
  DEPS cabin_hub_inputs cabin_hub_core cabin_proto seat_storage seat_common
       nlohmann_json::nlohmann_json)

seat_add_tests()
