seat_add_fuzzer(thesis_decoder_fuzz
  SOURCES thesis_decoder_fuzz.cpp
  DEPS firmware_bridge_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/thesis)

seat_add_fuzzer(v1_decoder_fuzz
  SOURCES v1_decoder_fuzz.cpp
  DEPS firmware_bridge_codec
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/v1)
