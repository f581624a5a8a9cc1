// What a panel needs before it starts, made the way an operator would: a self-signed TLS
// certificate for 127.0.0.1 (openssl) and accounts written by `cabin-panel add-user` itself.
// Shared by the panel's tests and benchmarks.
#pragma once

#include <chrono>
#include <string>

#include "test_support/child_process.hpp"

namespace panel_test {

// dir/panel.crt and dir/panel.key; the run's code and output.
inline test_support::RunResult make_self_signed_certificate(const std::string& dir) {
  return test_support::run_to_end(
      {"/usr/bin/openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256",
       "-nodes", "-keyout", dir + "/panel.key", "-out", dir + "/panel.crt", "-days", "1", "-subj",
       "/CN=127.0.0.1", "-addext", "subjectAltName=IP:127.0.0.1"},
      std::chrono::seconds(20));
}

// One account added to `accounts` by the panel binary (few PBKDF2 iterations: a test's speed).
inline test_support::RunResult add_account(const std::string& panel, const std::string& accounts,
                                           const std::string& user, const std::string& role,
                                           const std::string& password) {
  return test_support::run_to_end(
      {"/bin/sh", "-c",
       "printf '%s\\n' \"$0\" | \"$1\" add-user --accounts \"$2\" --user \"$3\" --role \"$4\" "
       "--iterations 1000",
       password, panel, accounts, user, role},
      std::chrono::seconds(20));
}

}  // namespace panel_test
