# pki: names, validity, CAs, signatures and documents (unit); the PKI directory and the node
# check on real files under /tmp (unit: files, no processes); the cabin-pki tool cross-checked
# with the openssl command (integration); the files given to Fast DDS's security plugins (dds).
# Every test's ctest name starts with "pki.": `ctest -R pki` runs them all.
find_program(OPENSSL_CLI openssl REQUIRED)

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

seat_add_test(pki_dir_test
  SOURCES pki_dir_test.cpp
  DEPS seat_pki nlohmann_json::nlohmann_json
  LABELS unit
  PREFIX pki.)

seat_add_test(cabin_pki_tool_test
  SOURCES cabin_pki_tool_test.cpp
  DEPS seat_pki
  LABELS integration
  PREFIX pki.)
target_compile_definitions(cabin_pki_tool_test PRIVATE
  CABIN_PKI="$<TARGET_FILE:cabin-pki>" OPENSSL_CLI="${OPENSSL_CLI}")
add_dependencies(cabin_pki_tool_test cabin-pki)
seat_test_needs(integration cabin-pki)

seat_add_test(pki_dds_test
  SOURCES pki_dds_test.cpp
  DEPS seat_pki cabin_dds
  LABELS dds
  PREFIX pki.)
