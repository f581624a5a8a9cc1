seat_add_fuzzer(thesis_decoder_fuzz
  SOURCES thesis_decoder_fuzz.cpp
  DEPS firmware_bridge_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/thesis)

seat_add_fuzzer(v1_decoder_fuzz
  SOURCES v1_decoder_fuzz.cpp
  DEPS firmware_bridge_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/v1)

# Each parser sits in a small library of its own beside the part that uses it (cabin_hub_inputs
# beside the hub's service, seat_agent_config beside SeatAgent, ...), so the fuzz build compiles
# the parsers and not the DDS endpoints and Eigen models around them. A harness lists the parsers'
# libraries as DEPS: those get libFuzzer's coverage.
seat_add_fuzzer(cdr_sample_fuzz
  SOURCES cdr_sample_fuzz.cpp
  DEPS cabin_proto cabin_seat_filter
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/cdr_sample)

seat_add_fuzzer(hub_input_fuzz
  SOURCES hub_input_fuzz.cpp
  DEPS cabin_hub_inputs cabin_hub_core
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/hub_input)

seat_add_fuzzer(agent_input_fuzz
  SOURCES agent_input_fuzz.cpp
  DEPS seat_dds_outbox seat_sensing seat_agent_config seat_agent_request seat_common
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/agent_input)
if(TARGET agent_input_fuzz)  # the outbox's header is the DDS link's own
  target_include_directories(agent_input_fuzz PRIVATE
    ${PROJECT_SOURCE_DIR}/seat-agent/cabin-link/src)
endif()

seat_add_fuzzer(file_format_fuzz
  SOURCES file_format_fuzz.cpp
  DEPS seat_scenario mat seat_recording cabin_sim_core
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/file_format)
