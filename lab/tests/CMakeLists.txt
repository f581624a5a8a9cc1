seat_add_test(seat_heatmap_test
  SOURCES heatmap_test.cpp
  DEPS seat_heatmap
  LABELS unit)

seat_add_test(comfort_oracle_test
  SOURCES comfort_oracle_test.cpp
  DEPS seat_comfort_oracle seat_closed_loop
  LABELS unit)

seat_add_test(closed_loop_test
  SOURCES closed_loop_test.cpp
  DEPS seat_closed_loop
  LABELS unit)

# The benchmarks' figures are a behaviour lock: a change to sensing, ALAS or the physics that moves
# any figure fails here until golden/ is updated on purpose (with the reason in the commit).
foreach(bench alas-bench accuracy-bench)
  add_test(NAME seat_lab.${bench}_matches_golden
           COMMAND sh -c "\"$1\" ${bench} --json | cmp - \"$2\""
                   sh $<TARGET_FILE:seat-lab> ${CMAKE_CURRENT_SOURCE_DIR}/golden/${bench}.json)
  set_tests_properties(seat_lab.${bench}_matches_golden PROPERTIES LABELS integration TIMEOUT 300)
endforeach()
seat_test_needs(integration seat-lab)

# seat-lab calibrate and analyze --calibration as processes, on CSV grids the test makes.
seat_add_test(calibrate_cli_test
  SOURCES calibrate_cli_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(calibrate_cli_test PRIVATE SEAT_LAB="$<TARGET_FILE:seat-lab>")
add_dependencies(calibrate_cli_test seat-lab)
