seat_add_test(lumbar_controller_test
  SOURCES lumbar_controller_test.cpp
  DEPS seat_control
  LABELS unit)
