# cabin_hub_control: the local control socket (Unix domain, JSON Lines) between cabin-ctl and the
# hub: a small server and a client call. docs/cabin-hub.md.
seat_add_library(cabin_hub_control
  SOURCES src/control_socket.cpp
  DEPS Threads::Threads)

seat_add_tests()
