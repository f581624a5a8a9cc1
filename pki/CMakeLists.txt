# pki: the cabin's DDS Security files.
#   seat_pki   node names and seat lists, validity periods, the certificate authorities (identity,
#              permissions), the governance and permissions documents, S/MIME signing
# OpenSSL 3's libcrypto, the library Fast DDS's security plugins verify with; tinyxml2, the
# parser they read the documents with (both come with libfastrtps-dev).
find_package(OpenSSL 3 REQUIRED)
find_package(tinyxml2 REQUIRED)

seat_add_library(seat_pki
  SOURCES
    src/authority.cpp
    src/documents.cpp
    src/names.cpp
    src/openssl.cpp
    src/signing.cpp
    src/validity.cpp
  PRIVATE_DEPS seat_common OpenSSL::Crypto tinyxml2::tinyxml2)

seat_add_tests()
