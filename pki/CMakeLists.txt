# pki: the cabin's DDS Security files.
#   seat_pki   node names and seat lists, validity periods
seat_add_library(seat_pki
  SOURCES
    src/names.cpp
    src/validity.cpp
  PRIVATE_DEPS seat_common)

seat_add_tests()
