# seat-agent tests
seat_add_test(seat_sensing_test
  SOURCES
    sensing_steps_test.cpp
    faults_test.cpp
    metrics_test.cpp
    surface_test.cpp
  DEPS seat_sensing
  LABELS unit)

seat_add_test(seat_recording_test
  SOURCES recording_test.cpp
  DEPS seat_recording
  LABELS unit)
target_compile_definitions(seat_recording_test PRIVATE
  SEAT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

seat_add_test(seat_heatmap_test
  SOURCES heatmap_test.cpp
  DEPS seat_heatmap
  LABELS unit)

# Separate binary: it replaces the global operator new to count allocations.
seat_add_test(seat_sensing_alloc_test
  SOURCES no_allocation_test.cpp
  DEPS seat_sensing
  LABELS unit)

seat_add_test(seat_maintenance_test
  SOURCES maintenance_test.cpp
  DEPS seat_maintenance seat_recording seat_physics nlohmann_json::nlohmann_json
  LABELS unit)
