seat_add_benchmark(decode_bench
  SOURCES decode_bench.cpp
  DEPS firmware_bridge_codec)

seat_add_benchmark(sensing_bench
  SOURCES sensing_bench.cpp
  DEPS seat_sensing)

seat_add_benchmark(sim_bench
  SOURCES sim_bench.cpp
  DEPS seat_physics)

seat_add_benchmark(storage_bench
  SOURCES storage_bench.cpp
  DEPS seat_storage)

seat_add_benchmark(fleet_ingest_bench
  SOURCES fleet_ingest_bench.cpp
  DEPS fleet_pg fleet_local_postgres)
