# pki: names, validity, CAs, signatures and documents (unit). Every test's ctest name starts with
# "pki.": `ctest -R pki` runs them all.
seat_add_test(pki_names_test
  SOURCES names_test.cpp
  DEPS seat_pki cabin_proto
  LABELS unit
  PREFIX pki.)

seat_add_test(pki_crypto_test
  SOURCES crypto_test.cpp
  DEPS seat_pki tinyxml2::tinyxml2
  LABELS unit
  PREFIX pki.)
