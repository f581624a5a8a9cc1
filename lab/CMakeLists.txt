# seat-lab: the seat engineer's bench tool. One file per subcommand in src/, each registering
# itself in main.cpp: fit-ogden, simulate (the simulator); analyze, render, calibrate (sensing);
# alas-bench (control).
seat_add_executable(seat-lab
  SOURCES
    src/main.cpp
  DEPS CLI11::CLI11 nlohmann_json::nlohmann_json)
