seat_add_test(seat_common_test
  SOURCES files_test.cpp numbers_test.cpp json_fields_test.cpp config_table_test.cpp
  DEPS seat_common
  LABELS unit)
