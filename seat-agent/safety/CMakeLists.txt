# seat_safety: the supervisor between the lumbar controller and the board. Pure; its own library
# so it can be reviewed, tested and certified apart from the controller.
seat_add_library(seat_safety
  SOURCES src/safety_supervisor.cpp)

seat_add_tests()
