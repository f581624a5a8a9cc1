seat_add_fuzzer(thesis_decoder_fuzz
  SOURCES thesis_decoder_fuzz.cpp
  DEPS firmware_bridge_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/thesis)

seat_add_fuzzer(v1_decoder_fuzz
  SOURCES v1_decoder_fuzz.cpp
  DEPS firmware_bridge_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/v1)

# The parsers that sit in libraries too large for the fuzz stage's budget (the hub's service and
# database, the agent's core and DDS link, the seat physics: Fast DDS endpoints and Eigen models
# that take minutes to compile), compiled here on their own. Each of these files references only
# the libraries linked below; a parser that needs more belongs in a library of its own.
set(src ${PROJECT_SOURCE_DIR})
add_library(fuzz_parser_sources STATIC
  ${src}/proto/src/seat_filter.cpp
  ${src}/cabin-hub/hub-service/src/hub_config.cpp
  ${src}/cabin-hub/hub-service/src/hub_control_request.cpp
  ${src}/cabin-hub/hub-service/src/hub_flight_state.cpp
  ${src}/seat-agent/cabin-link/src/dds_outbox.cpp
  ${src}/sim/src/passenger.cpp
  ${src}/sim/src/seat_scenario.cpp)
target_include_directories(fuzz_parser_sources PUBLIC
  ${src}/cabin-hub/hub-service/include
  ${src}/storage/include
  ${src}/seat-agent/agent/include
  ${src}/seat-agent/cabin-link/include
  ${src}/seat-agent/cabin-link/src
  ${src}/seat-agent/control/include
  ${src}/seat-agent/maintenance/include
  ${src}/seat-agent/safety/include
  ${src}/sim/include)
target_link_libraries(fuzz_parser_sources PUBLIC
  cabin_proto cabin_hub_core seat_recording seat_sensing seat_common mat firmware_bridge_codec
  cabin_sim_core fastcdr fastrtps nlohmann_json::nlohmann_json Boost::headers)

seat_add_fuzzer(cdr_sample_fuzz
  SOURCES cdr_sample_fuzz.cpp
  DEPS fuzz_parser_sources cabin_proto
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/cdr_sample)

seat_add_fuzzer(hub_input_fuzz
  SOURCES hub_input_fuzz.cpp
  DEPS fuzz_parser_sources cabin_hub_core
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/hub_input)

seat_add_fuzzer(agent_input_fuzz
  SOURCES agent_input_fuzz.cpp
  DEPS fuzz_parser_sources seat_sensing
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/agent_input)

seat_add_fuzzer(file_format_fuzz
  SOURCES file_format_fuzz.cpp
  DEPS fuzz_parser_sources mat seat_recording cabin_sim_core
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/file_format)
