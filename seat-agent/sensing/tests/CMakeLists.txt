seat_add_test(seat_sensing_test
  SOURCES
    sensing_steps_test.cpp
    faults_test.cpp
    metrics_test.cpp
    surface_test.cpp
  DEPS seat_sensing
  LABELS unit)

# Separate binary: it replaces the global operator new to count allocations.
seat_add_test(seat_sensing_alloc_test
  SOURCES no_allocation_test.cpp
  DEPS seat_sensing
  LABELS unit)

seat_add_test(seat_grid_calibration_test
  SOURCES grid_calibration_test.cpp
  DEPS seat_grid_calibration
  LABELS unit)
