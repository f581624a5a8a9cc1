# The hub's app layer as plain calls on a real SQLite file; its configuration.
seat_add_test(hub_service_test
  SOURCES hub_service_test.cpp
  DEPS cabin_hub_service
  LABELS unit)

seat_add_test(hub_config_test
  SOURCES hub_config_test.cpp
  DEPS cabin_hub_inputs
  LABELS unit)
target_compile_definitions(hub_config_test PRIVATE
  CABIN_HUB_EXAMPLE_CONFIG="${PROJECT_SOURCE_DIR}/config/cabin-hub.example.json"
  CABIN_HUB_DOC="${PROJECT_SOURCE_DIR}/docs/cabin-hub.md")
