seat_add_test(board_firmware_test
  SOURCES board_firmware_test.cpp
  DEPS board_sim
  LABELS unit)

seat_add_test(frame_source_test
  SOURCES frame_source_test.cpp
  DEPS board_sim
  LABELS unit)
