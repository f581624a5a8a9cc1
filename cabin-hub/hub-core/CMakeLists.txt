# cabin_hub_core: the hub's pure logic (no I/O, time passed in).
seat_add_library(cabin_hub_core
  SOURCES
    src/cabin_pressure.cpp
    src/compliance.cpp
    src/flight_phase.cpp
    src/isa.cpp
    src/profile_book.cpp
    src/types.cpp)

seat_add_tests()
