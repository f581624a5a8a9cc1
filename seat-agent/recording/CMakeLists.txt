# seat_recording: file adapters for sensing values (recordings as JSON Lines, CSV grids,
# calibration files, grid-mat calibrations), so seat_sensing stays free of I/O.
seat_add_library(seat_recording
  SOURCES
    src/calibration_grids.cpp
    src/csv_grid.cpp
    src/files.cpp
    src/grid_calibration_file.cpp
    src/recording.cpp
  DEPS seat_sensing seat_grid_calibration
  PRIVATE_DEPS seat_common nlohmann_json::nlohmann_json)

seat_add_tests()
