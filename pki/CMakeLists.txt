# pki: the cabin's DDS Security files (docs/cabin-pki.md).
#   seat_pki   node names and seat lists, the two certificate authorities (identity,
#              permissions), the governance and permissions documents, S/MIME signing, the PKI
#              directory (init, add, retire, renew) and the check of one node's directory
#   cabin-pki  the command line over it
# OpenSSL 3's libcrypto, the library Fast DDS's security plugins verify with; tinyxml2, the
# parser they read the documents with (both come with libfastrtps-dev).
find_package(OpenSSL 3 REQUIRED)
find_package(tinyxml2 REQUIRED)

seat_add_library(seat_pki
  SOURCES
    src/authority.cpp
    src/documents.cpp
    src/names.cpp
    src/node_check.cpp
    src/node_files.cpp
    src/openssl.cpp
    src/pki_dir.cpp
    src/signing.cpp
    src/validity.cpp
  PRIVATE_DEPS cabin_roles seat_common OpenSSL::Crypto tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)

seat_add_executable(cabin-pki
  SOURCES tools/cabin_pki_main.cpp
  DEPS seat_pki CLI11::CLI11
  COMPONENT cabin)

seat_add_tests()
