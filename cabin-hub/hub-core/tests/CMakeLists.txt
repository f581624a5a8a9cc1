# Hub logic as pure units: simulated time, no I/O.
foreach(name cabin_pressure_test flight_phase_test compliance_test profile_book_test)
  seat_add_test(${name}
    SOURCES ${name}.cpp
    DEPS cabin_hub_core
    LABELS unit)
endforeach()
