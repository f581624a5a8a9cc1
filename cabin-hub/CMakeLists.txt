# cabin-hub: the cabin server's hub (issue 6).
#   cabin_hub_core  pure logic, no I/O, time passed in: cabin pressure from all seats (robust to
#                   a failed or drifting sensor), depressurization by level and rate, the
#                   flight-phase machine and its lockouts, lockout compliance, passenger profiles.
# The cabin-hub process (DDS, storage) comes later and wires these to proto/ and storage/.

seat_add_library(cabin_hub_core
  SOURCES
    src/cabin_pressure.cpp
    src/compliance.cpp
    src/flight_phase.cpp
    src/isa.cpp
    src/profile_book.cpp
    src/types.cpp)
