# sim: the simulated seat and its boards.
#   seat_scenario   the passenger (anthropometry, the thesis link model) and the seat scenario
#                   files; pure and without Eigen, so the fuzz build reads scenarios alone
#   seat_physics    the seat as physics (pure, simulated time), on seat_scenario: PU foam (Ogden)
#                   and the torso-foam contact, lumbar pneumatics, FSRs and pneumatic sensors,
#                   cabin pressure, ground truth (docs/simulator.md)
#   board_sim       the boards' firmware behaviour (MC1 sketch, MC2 valves, v1 board with its
#                   watchdog) fed by a frame source, and the pseudo-terminal they speak on
#   seat-board-sim  runs a simulated board pair on a pseudo-terminal in real time
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

seat_add_library(board_sim
  SOURCES
    src/board_firmware.cpp
    src/frame_source.cpp
    src/pty_port.cpp
  DEPS firmware_bridge_codec)

seat_add_library(seat_scenario
  SOURCES
    src/passenger.cpp
    src/seat_scenario.cpp
  PRIVATE_DEPS seat_common)

seat_add_library(seat_physics
  SOURCES
    src/cabin.cpp
    src/fsr_model.cpp
    src/ogden.cpp
    src/pneumatics.cpp
    src/pressure_metrics.cpp
    src/rig.cpp
    src/rig_server.cpp
    src/seat_model.cpp
    src/seat_source.cpp
  DEPS seat_scenario board_sim mat firmware_bridge_codec Eigen3::Eigen
  PRIVATE_DEPS seat_common)

seat_add_executable(seat-board-sim
  SOURCES tools/seat_board_sim_main.cpp
  DEPS board_sim seat_physics CLI11::CLI11
  COMPONENT tools)

seat_add_tests()
