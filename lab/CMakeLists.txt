# lab: the seat engineer's bench tool and the two libraries it shares with tests and benchmarks.
#   seat_heatmap      heat-map PNGs of a pressure map (also for documentation figures)
#   seat_closed_loop  one simulated seat in closed loop (physics -> sensing -> ALAS -> safety)
#   seat_comfort_oracle  the best comfort the air-springs can give a case, and the fastest fill
#   seat-lab          one file per subcommand in src/, each registering itself in main.cpp:
#                     fit-ogden, simulate (the simulator); analyze, render, calibrate,
#                     accuracy-bench (sensing); alas-bench, rig (control and maintenance)
find_package(PNG REQUIRED)
seat_add_library(seat_heatmap
  SOURCES src/heatmap.cpp
  DEPS seat_sensing PNG::PNG)

seat_add_library(seat_closed_loop
  SOURCES src/closed_loop.cpp
  DEPS seat_physics seat_control seat_sensing seat_safety)

seat_add_library(seat_comfort_oracle
  SOURCES src/comfort_oracle.cpp src/seat_oracle.cpp
  DEPS seat_physics seat_control seat_sensing)

seat_add_executable(seat-lab
  SOURCES
    src/main.cpp
    src/analyze_command.cpp
    src/render_command.cpp
    src/sensing_input.cpp
    src/fit_ogden_command.cpp
    src/simulate_command.cpp
    src/alas_bench_command.cpp
    src/rig_command.cpp
    src/calibrate_command.cpp
    src/calibrate_grid.cpp
    src/accuracy_bench_command.cpp
  DEPS CLI11::CLI11 nlohmann_json::nlohmann_json seat_recording seat_heatmap seat_physics
       seat_control seat_closed_loop seat_comfort_oracle seat_maintenance
  COMPONENT tools)

seat_add_tests()
