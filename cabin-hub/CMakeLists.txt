# cabin-hub: the cabin server's hub. One folder per library:
#   hub-core     pure logic, no I/O, time passed in: cabin pressure from all seats (robust to a
#                failed or drifting sensor), depressurization by level and rate, the flight-phase
#                machine and its lockouts, lockout compliance, passenger profiles
#   hub-service  the app layer: hub-core + the cabin's messages (proto's IDL types) + the
#                database (storage), driven by values and a clock; no DDS, no sockets; the
#                hub's JSON configuration
#   hub-runtime  the local control socket (Unix domain, JSON Lines) between cabin-ctl and the
#                hub (cabin_hub_control), and the hub process's runtime (cabin_hub_runtime): the
#                event loop wiring the service to DDS, the database and that socket
#   tools        cabin-hub (one per cabin server), cabin-ctl (the crew's and technicians'
#                command line), cabin-fake-seat (a seat for the hub's process tests)
add_subdirectory(hub-core)
add_subdirectory(hub-service)
add_subdirectory(hub-runtime)

# The default profiles path is fixed when the executable is built; the runtime library takes it
# as an option.
seat_add_executable(cabin-hub
  SOURCES tools/cabin_hub_main.cpp
  DEPS cabin_hub_runtime seat_common seat_pki CLI11::CLI11
  COMPONENT cabin)
target_compile_definitions(cabin-hub PRIVATE CABIN_DDS_PROFILES="${SEAT_DDS_PROFILES}")

seat_add_executable(cabin-ctl
  SOURCES tools/cabin_ctl_main.cpp
  DEPS cabin_hub_control seat_common seat_storage CLI11::CLI11 nlohmann_json::nlohmann_json
  COMPONENT cabin)

# A seat for the hub's process tests: status, pressure, command results, a maintenance record
# resent until acknowledged.
seat_add_executable(cabin-fake-seat
  SOURCES tools/fake_seat_main.cpp
  DEPS cabin_dds seat_common CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(cabin-fake-seat PRIVATE
  CABIN_DDS_PROFILES="${SEAT_DDS_PROFILES}")
