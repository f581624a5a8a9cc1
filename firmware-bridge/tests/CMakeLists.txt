seat_add_test(thesis_protocol_test
  SOURCES thesis_protocol_test.cpp
  DEPS firmware_bridge_codec
  LABELS unit)

seat_add_test(v1_protocol_test
  SOURCES v1_protocol_test.cpp
  DEPS firmware_bridge_codec
  LABELS unit)

seat_add_test(electrical_test
  SOURCES electrical_test.cpp
  DEPS firmware_bridge_codec
  LABELS unit)

seat_add_test(serial_link_test
  SOURCES serial_link_test.cpp
  DEPS firmware_bridge_serial
  LABELS integration)
target_compile_definitions(serial_link_test PRIVATE SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>")
add_dependencies(serial_link_test seat-board-sim)

seat_add_test(seat_link_cli_test
  SOURCES seat_link_cli_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(seat_link_cli_test PRIVATE
  SEAT_BOARD_SIM="$<TARGET_FILE:seat-board-sim>" SEAT_LINK="$<TARGET_FILE:seat-link>")
add_dependencies(seat_link_cli_test seat-board-sim seat-link)
