# The supervisor's specification: narrated timelines with time passed in.
seat_add_test(safety_supervisor_test
  SOURCES safety_supervisor_test.cpp
  DEPS seat_safety
  LABELS unit)

# The sensors that can lie: cabin sensor range and stuck checks, stale pneumatics in a
# depressurization, the faults sensing reports.
seat_add_test(safety_sensor_checks_test
  SOURCES safety_sensor_checks_test.cpp
  DEPS seat_safety
  LABELS unit)
