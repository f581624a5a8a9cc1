seat_add_fuzzer(thesis_decoder_fuzz
  SOURCES thesis_decoder_fuzz.cpp
  DEPS firmware_bridge_codec)

seat_add_fuzzer(v1_decoder_fuzz
  SOURCES v1_decoder_fuzz.cpp
  DEPS firmware_bridge_codec)
