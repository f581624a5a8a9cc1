# Hub logic as pure units: simulated time, no I/O.
seat_add_test(cabin_pressure_test
  SOURCES cabin_pressure_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

seat_add_test(flight_phase_test
  SOURCES flight_phase_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

seat_add_test(compliance_test
  SOURCES compliance_test.cpp
  DEPS cabin_hub_core
  LABELS unit)

seat_add_test(profile_book_test
  SOURCES profile_book_test.cpp
  DEPS cabin_hub_core
  LABELS unit)
