# Hub logic as pure units: simulated time, no I/O.
seat_add_test(cabin_pressure_test
  SOURCES cabin_pressure_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

seat_add_test(flight_phase_test
  SOURCES flight_phase_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

seat_add_test(compliance_test
  SOURCES compliance_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

seat_add_test(profile_book_test
  SOURCES profile_book_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

# The hub's app layer (cabin_hub_service) as plain calls on a real SQLite file; its config.
seat_add_test(hub_service_test
  SOURCES hub_service_test.cpp
  DEPS cabin_hub_service
  LABELS unit)

seat_add_test(hub_config_test
  SOURCES hub_config_test.cpp
  DEPS cabin_hub_service
  LABELS unit)
target_compile_definitions(hub_config_test PRIVATE
  CABIN_HUB_EXAMPLE_CONFIG="${PROJECT_SOURCE_DIR}/config/cabin-hub.example.json")

# cabin-hub, cabin-ctl, dds-probe and cabin-fake-seat as processes on loopback DDS, each test on
# its own domain id (tests/proto/test_domain.hpp).
seat_add_test(hub_process_test
  SOURCES hub_process_test.cpp
  DEPS nlohmann_json::nlohmann_json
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
