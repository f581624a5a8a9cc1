// Domain ids for the DDS tests: each test on its own domain, so tests running at the same time
// (ctest -j, several engineers on one machine) never hear each other. ctest runs every test in
// its own process, so the process id spreads them: getpid() % 200 plus a per-test offset below
// 32 stays within the RTPS port formula's 0..232.
#pragma once

#include <unistd.h>

#include <cstdlib>

namespace proto_test {

inline int test_domain(int offset) {
  return static_cast<int>(::getpid() % 200) + offset;  // offset: 0..32, distinct per test
}

// The DDS tests choose their profiles explicitly; a profiles file from the environment would
// change what they test. Call before any DDS entity exists.
inline void ignore_profiles_from_environment() { ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE"); }

}  // namespace proto_test
