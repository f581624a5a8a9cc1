seat_add_test(seat_recording_test
  SOURCES recording_test.cpp
  DEPS seat_recording
  LABELS unit)
target_compile_definitions(seat_recording_test PRIVATE
  SEAT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

seat_add_test(seat_calibration_grids_test
  SOURCES calibration_grids_test.cpp
  DEPS seat_recording
  LABELS unit)
