# seat_control: ALAS, the set-point search and the air-spring pressure loop. Pure.
seat_add_library(seat_control
  SOURCES src/lumbar_controller.cpp
  DEPS seat_sensing seat_safety)

seat_add_tests()
