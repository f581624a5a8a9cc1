# mat: the pressure mat as data (grid, sensor places, regions, calibration curves), shared by the
# simulator (the physical mat) and the sensing pipeline (what the agent believes about it).
seat_add_library(mat
  SOURCES src/mat_spec.cpp
  PRIVATE_DEPS seat_common nlohmann_json::nlohmann_json)

seat_add_tests()
