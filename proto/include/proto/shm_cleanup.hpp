// Removes the Fast DDS shared-memory files a killed process left in /dev/shm. Fast DDS 2.9 keeps
// each segment ("fastrtps_<id>", "fastrtps_port<port>") beside a lock file ("<name>_el" or
// "<name>_sl") that its owner holds with flock() while alive; a lock nobody holds means the
// owner died, so the segment, its lock files and its "sem.<name>_mutex" go. Files of live
// processes, files of other users and names it does not know are left alone.
//
// The tests do not need it: they use the "cabin_loopback" profile, UDPv4 only, which creates no
// shared memory. It is for the cabin-network profile (UDPv4 + SHM) after a crash.
//
//   proto::ShmCleanup r = proto::remove_stale_fastdds_shm();   // r.removed: names removed
#pragma once

#include <string>
#include <vector>

namespace proto {

struct ShmCleanup {
  std::vector<std::string> removed;  // segment names removed (with their lock files)
  std::size_t kept = 0;              // segments still held by a live process
};

ShmCleanup remove_stale_fastdds_shm(const std::string& dir = "/dev/shm");

}  // namespace proto
