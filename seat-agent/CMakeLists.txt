# seat-agent: sensing (issue 4), control and safety (issue 5), the seat-agent process.
#   seat_sensing    pure: raw board frame -> pressure map -> metrics; calibration sets (values)
#   seat_recording  file adapters: recordings (JSON Lines), CSV grids, calibration files
#   safety/         seat_safety, the supervisor with the last word over every command

add_subdirectory(safety)

# seat_control: ALAS, the set-point search and the air-spring pressure loop (pure).
seat_add_library(seat_control
  SOURCES src/lumbar_controller.cpp
  DEPS seat_sensing seat_safety)

seat_add_library(seat_sensing
  SOURCES
    src/calibration_set.cpp
    src/grid_mat.cpp
    src/metrics.cpp
    src/pchip.cpp
    src/pressure_map.cpp
    src/pressure_pipeline.cpp
    src/pressure_surface.cpp
    src/sensing_config.cpp
  DEPS mat firmware_bridge_codec
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

seat_add_library(seat_recording
  SOURCES
    src/csv_grid.cpp
    src/files.cpp
    src/recording.cpp
  DEPS seat_sensing
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
