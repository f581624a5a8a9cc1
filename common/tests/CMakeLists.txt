seat_add_test(seat_common_test
  SOURCES exit_status_test.cpp files_test.cpp numbers_test.cpp json_fields_test.cpp
          config_table_test.cpp local_control_test.cpp service_notify_test.cpp
          unit_serial_test.cpp hex_test.cpp
  DEPS seat_common
  LABELS unit)
