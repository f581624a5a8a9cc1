# pki: names and validity (unit). Every test's ctest name starts with "pki.": `ctest -R pki` runs
# them all.
seat_add_test(pki_names_test
  SOURCES names_test.cpp
  DEPS seat_pki cabin_proto
  LABELS unit
  PREFIX pki.)
