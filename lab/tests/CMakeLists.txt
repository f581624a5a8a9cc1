seat_add_test(seat_heatmap_test
  SOURCES heatmap_test.cpp
  DEPS seat_heatmap
  LABELS unit)

seat_add_test(closed_loop_test
  SOURCES closed_loop_test.cpp
  DEPS seat_closed_loop
  LABELS unit)
