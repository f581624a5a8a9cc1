// What the hub's and the seat agent's local control sockets share: who is asking (the peer's
// credentials from the kernel, SO_PEERCRED), what they may do (three permission levels, each
// granted to configured groups), whether a request is still wanted (its deadline), and the
// directory the default sockets live in. docs/security.md "Local control sockets".
//
//   const common::PermissionPolicy policy = common::PermissionPolicy::resolve(
//       config.control_groups, "control.", ::geteuid());  // throws ParameterError
//   const std::optional<common::PeerCredentials> peer = common::peer_credentials(fd);
//   if (auto why = policy.refusal(peer, common::Permission::kCrew, "lockout")) return
//       common::forbidden_line(*why);
//   if (common::deadline_state(request, common::wall_clock_ms()) ==
//       common::DeadlineState::kPassed) ...
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace common {

// The process at the other end of a connected Unix socket, as the kernel saw it at connect.
struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  // supplementary groups (SO_PEERGROUPS), the primary gid among them
};

// nullopt if fd is not a connected Unix socket (then nothing is allowed).
std::optional<PeerCredentials> peer_credentials(int fd);
// {"uid": ..., "gid": ..., "pid": ...}: what an audit entry or a log line carries.
nlohmann::json peer_json(const PeerCredentials& peer);

// Ordered: each level may do what the levels below it may.
enum class Permission : std::uint8_t {
  kNone,         // not even status
  kRead,         // status and queries
  kCrew,         // lockout, flight phase, comfort and passenger commands
  kMaintenance,  // procedures, fault resets, calibration, recording, manual actuation
};
std::string_view to_string(Permission level);

// The configuration: group names per level (resolved to gids at start).
struct PermissionGroups {
  std::vector<std::string> read;
  std::vector<std::string> crew;
  std::vector<std::string> maintenance;
  bool operator==(const PermissionGroups&) const = default;
};

// Who may do what. Root (uid 0) and the service's own uid may do everything; a member of a
// maintenance group may do everything too, of a crew group crew and read. Anyone else who can
// connect may read when no read group is configured, and nothing when one is.
class PermissionPolicy {
 public:
  // Looks each name up with getgrnam; an unknown name throws ParameterError at
  // "<prefix>read_groups[i]" (or crew_groups, maintenance_groups).
  static PermissionPolicy resolve(const PermissionGroups& groups, const std::string& key_prefix,
                                  uid_t service_uid);
  // Everything for root and service_uid, read for anyone else (no groups configured).
  explicit PermissionPolicy(uid_t service_uid) : service_uid_(service_uid) {}

  Permission level(const PeerCredentials& peer) const;
  // nullopt when peer may do what needs `needed`; else why not, naming the level and the groups
  // that grant it ("lockout needs the crew level (groups: cabin-crew); uid 65534 has read").
  std::optional<std::string> refusal(const std::optional<PeerCredentials>& peer, Permission needed,
                                     std::string_view what) const;

 private:
  struct Level {
    std::vector<std::string> names;
    std::vector<gid_t> gids;
  };
  bool member(const PeerCredentials& peer, const Level& level) const;
  uid_t service_uid_;
  Level read_, crew_, maintenance_;
};

// {"ok":false,"error":"forbidden","message":message}
std::string forbidden_line(const std::string& message);

// A request's deadline: "deadline_ms", wall-clock milliseconds since the Unix epoch (client and
// server share the host's clock). Absent: no deadline.
inline constexpr const char* kDeadlineKey = "deadline_ms";
enum class DeadlineState : std::uint8_t { kNone, kPending, kPassed, kInvalid };
DeadlineState deadline_state(const nlohmann::json& request, std::int64_t now_ms);
// {"ok":false,"error":"deadline_exceeded","message":...} saying by how much it was missed.
std::string deadline_exceeded_line(const nlohmann::json& request, std::int64_t now_ms);
// What a client adds to its request: now + timeout_ms.
void set_deadline(nlohmann::json& request, std::int64_t timeout_ms);
std::int64_t wall_clock_ms();

// The directory of a service's default socket: created (mode 0750, owned by this process's
// effective uid and gid) if missing; an error, saying what is wrong, if it is not a directory,
// belongs to another user, or lets others (not the owner nor its group) in.
std::optional<std::string> ensure_private_directory(const std::string& dir);

}  // namespace common
