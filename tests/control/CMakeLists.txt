seat_add_test(lumbar_controller_test
  SOURCES lumbar_controller_test.cpp
  DEPS seat_control
  LABELS unit)

seat_add_test(closed_loop_test
  SOURCES closed_loop_test.cpp
  DEPS seat_closed_loop
  LABELS unit)
