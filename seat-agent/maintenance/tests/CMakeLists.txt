seat_add_test(seat_maintenance_test
  SOURCES maintenance_test.cpp
  DEPS seat_maintenance seat_recording seat_physics nlohmann_json::nlohmann_json
  LABELS unit)
