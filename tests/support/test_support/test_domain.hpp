// Domain ids for the DDS tests: each test on its own domain, so tests running at the same time
// (ctest -j, several engineers on one machine) never hear each other. ctest runs every test in
// its own process, so the process id spreads them: getpid() % 150 plus a per-test offset below
// 83 stays within the RTPS port formula's 0..232. Offsets in use: proto 0..13, 14..17
// (dds_discovery_test) and 18, 33..34 (dds_hub_peers_test; both listen on
// proto::default_discovery_port), pki 4..9 (its own suite), cabin-hub 19..27, seat-agent
// 28..32, security 40..51, cabin-sim 13..19 and 26 (loopback) and 60..64 (hosts, each in namespaces
// of its own), cabin-panel 66..71, fleet 78..79, fleet-sim 80..81.
#pragma once

#include <unistd.h>

#include <cstdlib>

namespace proto_test {

inline int test_domain(int offset) {
  return static_cast<int>(::getpid() % 150) + offset;  // offset: 0..82, distinct per test
}

// The DDS tests choose their profiles explicitly; a profiles file from the environment would
// change what they test. Call before any DDS entity exists.
inline void ignore_profiles_from_environment() { ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE"); }

}  // namespace proto_test
