# cabin-hub, cabin-ctl, dds-probe and cabin-fake-seat as processes on loopback DDS, each test on
# its own domain id (test_support/test_domain.hpp).
seat_add_test(hub_process_test
  SOURCES hub_process_test.cpp
  DEPS cabin_dds seat_storage nlohmann_json::nlohmann_json
  LABELS dds)
target_compile_definitions(hub_process_test PRIVATE
  CABIN_HUB="$<TARGET_FILE:cabin-hub>"
  CABIN_CTL="$<TARGET_FILE:cabin-ctl>"
  CABIN_FAKE_SEAT="$<TARGET_FILE:cabin-fake-seat>"
  DDS_PROBE="$<TARGET_FILE:dds-probe>"
  CABIN_DDS_PROFILES="${PROJECT_SOURCE_DIR}/proto/config/cabin-dds.xml")
add_dependencies(hub_process_test cabin-hub cabin-ctl cabin-fake-seat dds-probe)

# cabin-ctl calibration as a process on a real SQLite file made with the storage layer (no hub).
seat_add_test(cabin_ctl_calibration_test
  SOURCES cabin_ctl_calibration_test.cpp
  DEPS seat_storage nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(cabin_ctl_calibration_test PRIVATE CABIN_CTL="$<TARGET_FILE:cabin-ctl>")
add_dependencies(cabin_ctl_calibration_test cabin-ctl)
