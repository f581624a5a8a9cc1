# seat_maintenance_options: which procedure, and each one's options, as values; what the agent's
# configuration and control requests need, without the procedures' Eigen code.
seat_add_library(seat_maintenance_options
  SOURCES src/maintenance_options.cpp)

# seat_maintenance: the mat's maintenance procedures (docs/sensing.md "Maintenance"). Pure.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
seat_add_library(seat_maintenance
  SOURCES src/maintenance.cpp
  DEPS seat_maintenance_options seat_sensing firmware_bridge_codec mat
  PRIVATE_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen)

seat_add_tests()
