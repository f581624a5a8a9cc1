// The library's one error. Every function of seat_pki that makes or changes files or keys throws
// PkiError saying what failed and which file ("/srv/cabin-pki/ca/identity_ca.key: cannot read:
// No such file or directory", "seats.txt:4: seat 3L: the letter must be A..K"). The checks
// (check_node, node_name, verify_* ...) return their findings instead and never throw.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace pki {

// kBadInput: what the caller asked for cannot be done (a bad seat range, a node that already
// exists, a non-empty output directory); kFailed: the work itself failed (I/O, OpenSSL).
enum class ErrorKind : std::uint8_t { kFailed, kBadInput };

class PkiError : public std::runtime_error {
 public:
  explicit PkiError(const std::string& what, ErrorKind kind = ErrorKind::kFailed)
      : std::runtime_error(what), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace pki
