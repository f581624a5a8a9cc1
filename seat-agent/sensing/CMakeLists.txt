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

seat_add_tests()
