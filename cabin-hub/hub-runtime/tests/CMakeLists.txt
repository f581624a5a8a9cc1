seat_add_test(control_socket_test
  SOURCES control_socket_test.cpp
  DEPS cabin_hub_control
  LABELS unit threaded)
