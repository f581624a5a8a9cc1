# seat_sensing: raw board frame -> pressure map -> metrics; calibration sets as values. Pure.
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
  PRIVATE_DEPS seat_common nlohmann_json::nlohmann_json)

# seat_grid_calibration: per-cell count -> load calibration of any grid mat, its fits and their
# cross-validation. Pure; kept out of seat_sensing so the agent and the fuzzers do not carry the
# fitting code.
seat_add_library(seat_grid_calibration
  SOURCES
    src/grid_calibration.cpp
    src/grid_calibration_fit.cpp
    src/grid_calibration_cv.cpp
    src/grid_cell_monotone.cpp
    src/grid_cell_power.cpp
    src/grid_cell_exponential.cpp
  DEPS seat_sensing)

seat_add_tests()
