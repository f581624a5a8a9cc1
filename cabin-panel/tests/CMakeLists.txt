# The pure core, fed by values and a clock.
foreach(t accounts sessions rate_limiter cabin_view actions)
  seat_add_test(panel_${t}_test
    SOURCES ${t}_test.cpp
    DEPS cabin_panel_core
    LABELS unit
    PREFIX "panel.")
endforeach()

