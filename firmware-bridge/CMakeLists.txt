# firmware-bridge: the host side of the seat's serial link.
#   codec      pure: bytes <-> BoardFrame / commands, both protocols, no I/O
#   serial     Boost.Asio transport: open, configure, read, stale detection, reconnect
#   seat-link  the technician's serial tool

seat_add_library(firmware_bridge_codec
  SOURCES
    src/board_frame.cpp
    src/decoder_stats.cpp
    src/electrical.cpp
    src/thesis_protocol.cpp
    src/v1_protocol.cpp)

seat_add_library(firmware_bridge_serial
  SOURCES src/serial_link.cpp
  DEPS firmware_bridge_codec Boost::headers Threads::Threads)

seat_add_executable(seat-link
  SOURCES tools/seat_link_main.cpp
  DEPS firmware_bridge_serial CLI11::CLI11 nlohmann_json::nlohmann_json
  COMPONENT seat)

seat_add_tests()
