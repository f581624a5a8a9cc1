# seat-lab: the seat engineer's bench tool. One file per subcommand in src/, each registering
# itself in main.cpp: fit-ogden, simulate (the simulator); analyze, render, calibrate (sensing);
# alas-bench (control).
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
    src/accuracy_bench_command.cpp
  DEPS CLI11::CLI11 nlohmann_json::nlohmann_json seat_recording seat_heatmap seat_physics seat_control seat_closed_loop seat_maintenance)

# Heat-map PNG renderer (also for documentation figures and tests).
find_package(PNG REQUIRED)
add_library(seat_heatmap src/heatmap.cpp)
target_include_directories(seat_heatmap PUBLIC src)
target_link_libraries(seat_heatmap PUBLIC seat_sensing PNG::PNG)
seat_apply_warnings(seat_heatmap)

# One simulated seat in closed loop (physics -> sensing -> ALAS -> safety), for benchmarks and tests.
add_library(seat_closed_loop src/closed_loop.cpp)
target_include_directories(seat_closed_loop PUBLIC src)
target_link_libraries(seat_closed_loop PUBLIC seat_physics seat_control seat_sensing seat_safety)
seat_apply_warnings(seat_closed_loop)
