seat_add_benchmark(decode_bench
  SOURCES decode_bench.cpp
  DEPS firmware_bridge_codec)
