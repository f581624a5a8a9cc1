# sim: the simulated seat and its boards.
#   board_sim       the boards' firmware behaviour (MC1 sketch, MC2 valves, v1 board with its
#                   watchdog) fed by a frame source, and the pseudo-terminal they speak on
#   seat-board-sim  runs a simulated board pair on a pseudo-terminal in real time

seat_add_library(board_sim
  SOURCES
    src/board_firmware.cpp
    src/frame_source.cpp
    src/pty_port.cpp
  DEPS firmware_bridge_codec)

seat_add_executable(seat-board-sim
  SOURCES tools/seat_board_sim_main.cpp
  DEPS board_sim CLI11::CLI11)
