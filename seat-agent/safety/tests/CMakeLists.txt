# The supervisor's specification: narrated timelines with time passed in.
seat_add_test(safety_supervisor_test
  SOURCES safety_supervisor_test.cpp
  DEPS seat_safety
  LABELS unit)
