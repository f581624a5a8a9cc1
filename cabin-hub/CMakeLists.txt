# cabin-hub: the cabin server's hub (issue 6).
#   cabin_hub_core  pure logic, no I/O, time passed in: cabin pressure from all seats (robust to
#                   a failed or drifting sensor), depressurization by level and rate, the
#                   flight-phase machine and its lockouts, lockout compliance, passenger profiles.
# cabin_hub_service, cabin_hub_control and the executables below wire them to proto/ and storage/

seat_add_library(cabin_hub_core
  SOURCES
    src/cabin_pressure.cpp
    src/compliance.cpp
    src/flight_phase.cpp
    src/isa.cpp
    src/profile_book.cpp
    src/types.cpp)

# cabin_hub_service  the app layer: cabin_hub_core + the cabin's messages (proto's IDL types) +
#                    the database (storage), driven by values and a clock; no DDS, no sockets.
#                    Also the hub's JSON configuration.
seat_add_library(cabin_hub_service
  SOURCES
    src/hub_config.cpp
    src/hub_service.cpp
  DEPS cabin_hub_core cabin_proto seat_storage nlohmann_json::nlohmann_json)

# cabin_hub_control  the local control socket (Unix domain, JSON Lines) between cabin-ctl and
#                    the hub: a small server and a client call. docs/cabin-hub.md.
seat_add_library(cabin_hub_control
  SOURCES src/control_socket.cpp
  DEPS Threads::Threads)

find_package(spdlog REQUIRED)

# The tools default to the DDS profiles in this source tree, like proto's tools.
set(CABIN_HUB_DDS_PROFILES ${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml)

# cabin-hub: the process (DDS + control socket + SQLite), one per cabin server.
seat_add_executable(cabin-hub
  SOURCES tools/cabin_hub_main.cpp
  DEPS cabin_hub_service cabin_hub_control cabin_dds CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(cabin-hub PRIVATE CABIN_DDS_PROFILES="${CABIN_HUB_DDS_PROFILES}")

# cabin-ctl: the crew's and technicians' command line.
seat_add_executable(cabin-ctl
  SOURCES tools/cabin_ctl_main.cpp
  DEPS cabin_hub_control seat_storage CLI11::CLI11 nlohmann_json::nlohmann_json)

# cabin-fake-seat: a seat for the hub's process tests (status, pressure, command results, a
# maintenance record resent until acknowledged).
seat_add_executable(cabin-fake-seat
  SOURCES tools/fake_seat_main.cpp
  DEPS cabin_dds CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(cabin-fake-seat PRIVATE
  CABIN_DDS_PROFILES="${CABIN_HUB_DDS_PROFILES}")
