seat_add_test(mat_spec_test
  SOURCES mat_spec_test.cpp
  DEPS mat
  LABELS unit)
target_compile_definitions(mat_spec_test PRIVATE
  SEAT_THESIS_MAT_JSON="${PROJECT_SOURCE_DIR}/config/mats/thesis.json")
