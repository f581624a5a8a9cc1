seat_add_test(board_firmware_test
  SOURCES board_firmware_test.cpp
  DEPS board_sim
  LABELS unit)

# The seat physics: the thesis checks (docs/simulator.md) and the model's parts.
foreach(name ogden_test passenger_test seat_model_test seat_scenario_test)
  seat_add_test(${name}
    SOURCES ${name}.cpp
    DEPS seat_physics
    LABELS unit)
  target_compile_definitions(${name} PRIVATE
    SEAT_SIM_DATA_DIR="${PROJECT_SOURCE_DIR}/sim/data")
endforeach()

# The calibration rig's line protocol on the simulated seat (seat-board-sim --rig-pty).
seat_add_test(rig_server_test
  SOURCES rig_server_test.cpp
  DEPS seat_physics
  LABELS unit)
