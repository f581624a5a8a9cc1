# cabin_hub_control: the local control socket (Unix domain, JSON Lines) between cabin-ctl and the
# hub: a small server and a client call. docs/cabin-hub.md. Its own library: cabin-ctl needs the
# client, not the hub.
seat_add_library(cabin_hub_control
  SOURCES src/control_socket.cpp
  DEPS seat_common Threads::Threads)

# cabin_hub_runtime: the hub process around cabin_hub::Hub: the database held exclusively, the
# cabin network (DDS), the control socket, one event loop, and the JSON Lines log.
find_package(spdlog REQUIRED)
seat_add_library(cabin_hub_runtime
  SOURCES
    src/hub_dds.cpp
    src/hub_log.cpp
    src/hub_runtime.cpp
  DEPS cabin_hub_service cabin_hub_control cabin_dds
  PRIVATE_DEPS seat_common spdlog::spdlog)

seat_add_tests()
