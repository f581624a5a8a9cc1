seat_add_test(board_firmware_test
  SOURCES board_firmware_test.cpp
  DEPS board_sim
  LABELS unit)
