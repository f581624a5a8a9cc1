# cabin_hub_service: hub-core + the cabin's messages + the database, driven by values and a
# clock; no DDS, no sockets. Also the hub's JSON configuration.
seat_add_library(cabin_hub_service
  SOURCES
    src/hub_config.cpp
    src/hub_service.cpp
  DEPS cabin_hub_core cabin_proto seat_storage nlohmann_json::nlohmann_json
  PRIVATE_DEPS seat_common)

seat_add_tests()
