#include "common/local_control.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <limits>
#include <system_error>

#include "common/config_table.hpp"

namespace common {
namespace {

// A peer in more supplementary groups than this is judged on the first ones the kernel gives.
constexpr std::size_t kMaxPeerGroups = 256;
constexpr mode_t kPrivateDirectoryMode = 0750;

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace

std::optional<PeerCredentials> peer_credentials(int fd) {
  ucred cred{};
  socklen_t len = sizeof cred;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0 || len != sizeof cred) {
    return std::nullopt;
  }
  PeerCredentials peer{cred.pid, cred.uid, cred.gid, {}};
  std::vector<gid_t> groups(kMaxPeerGroups);
  socklen_t bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) == 0) {
    groups.resize(bytes / sizeof(gid_t));
    peer.groups = std::move(groups);
  }
  if (std::find(peer.groups.begin(), peer.groups.end(), peer.gid) == peer.groups.end()) {
    peer.groups.push_back(peer.gid);
  }
  return peer;
}

nlohmann::json peer_json(const PeerCredentials& peer) {
  return {{"uid", peer.uid}, {"gid", peer.gid}, {"pid", peer.pid}};
}

std::string_view to_string(Permission level) {
  switch (level) {
    case Permission::kNone:
      return "none";
    case Permission::kRead:
      return "read";
    case Permission::kCrew:
      return "crew";
    case Permission::kMaintenance:
      return "maintenance";
  }
  return "none";
}

PermissionPolicy PermissionPolicy::resolve(const PermissionGroups& groups,
                                           const std::string& key_prefix, uid_t service_uid) {
  PermissionPolicy policy(service_uid);
  const auto resolve_level = [&](const std::vector<std::string>& names, const char* key,
                                 Level& out) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      const group* g = ::getgrnam(names[i].c_str());
      if (g == nullptr) {
        throw ParameterError(key_prefix + key + "[" + std::to_string(i) + "]",
                             "no group \"" + names[i] + "\" on this host (getgrnam)");
      }
      out.names.push_back(names[i]);
      out.gids.push_back(g->gr_gid);
    }
  };
  resolve_level(groups.read, "read_groups", policy.read_);
  resolve_level(groups.crew, "crew_groups", policy.crew_);
  resolve_level(groups.maintenance, "maintenance_groups", policy.maintenance_);
  return policy;
}

bool PermissionPolicy::member(const PeerCredentials& peer, const Level& level) const {
  return std::any_of(level.gids.begin(), level.gids.end(), [&](gid_t gid) {
    return std::find(peer.groups.begin(), peer.groups.end(), gid) != peer.groups.end() ||
           peer.gid == gid;
  });
}

Permission PermissionPolicy::level(const PeerCredentials& peer) const {
  if (peer.uid == 0 || peer.uid == service_uid_) return Permission::kMaintenance;
  if (member(peer, maintenance_)) return Permission::kMaintenance;
  if (member(peer, crew_)) return Permission::kCrew;
  if (read_.gids.empty() || member(peer, read_)) return Permission::kRead;
  return Permission::kNone;
}

std::optional<std::string> PermissionPolicy::refusal(const std::optional<PeerCredentials>& peer,
                                                     Permission needed,
                                                     std::string_view what) const {
  if (!peer) {
    return std::string(what) + " needs the " + std::string(to_string(needed)) +
           " level; the caller's credentials are unknown";
  }
  const Permission has = level(*peer);
  if (has >= needed) return std::nullopt;
  std::vector<std::string> granting;
  if (needed <= Permission::kRead) {
    granting.insert(granting.end(), read_.names.begin(), read_.names.end());
  }
  if (needed <= Permission::kCrew) {
    granting.insert(granting.end(), crew_.names.begin(), crew_.names.end());
  }
  granting.insert(granting.end(), maintenance_.names.begin(), maintenance_.names.end());
  return std::string(what) + " needs the " + std::string(to_string(needed)) + " level (" +
         (granting.empty() ? std::string("root or the service's user only")
                           : "groups: " + join(granting)) +
         "); uid " + std::to_string(peer->uid) + " gid " + std::to_string(peer->gid) + " has " +
         std::string(to_string(has));
}

std::string forbidden_line(const std::string& message) {
  return nlohmann::json{{"ok", false}, {"error", "forbidden"}, {"message", message}}.dump(
      -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

DeadlineState deadline_state(const nlohmann::json& request, std::int64_t now_ms) {
  if (!request.is_object()) return DeadlineState::kNone;
  const auto it = request.find(kDeadlineKey);
  if (it == request.end()) return DeadlineState::kNone;
  if (!it->is_number_integer()) return DeadlineState::kInvalid;
  // Past 2^63 - 1 ms (JSON reads up to 2^64 - 1): a deadline that never comes, not one that wraps
  // to a negative time and has passed.
  if (it->is_number_unsigned() &&
      it->get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    return DeadlineState::kPending;
  }
  return it->get<std::int64_t>() < now_ms ? DeadlineState::kPassed : DeadlineState::kPending;
}

std::string deadline_exceeded_line(const nlohmann::json& request, std::int64_t now_ms) {
  const std::int64_t deadline = request.value(kDeadlineKey, std::int64_t{0});
  // In 64 unsigned bits: a deadline long before the epoch puts the difference beyond int64_t
  // (and a passed deadline's difference is positive, so it fits).
  const std::uint64_t late_ms =
      static_cast<std::uint64_t>(now_ms) - static_cast<std::uint64_t>(deadline);
  nlohmann::json out{{"ok", false},
                     {"error", "deadline_exceeded"},
                     {"message", "the request's deadline passed " + std::to_string(late_ms) +
                                     " ms before it could run; not executed"}};
  if (request.is_object() && request.contains("id")) out["id"] = request["id"];
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::int64_t wall_clock_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void set_deadline(nlohmann::json& request, std::int64_t timeout_ms) {
  request[kDeadlineKey] = wall_clock_ms() + timeout_ms;
}

std::optional<std::string> ensure_private_directory(const std::string& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) return dir + ": " + errno_text(errno);
    if (::mkdir(dir.c_str(), kPrivateDirectoryMode) != 0 && errno != EEXIST) {
      return dir + ": cannot create the socket directory: " + errno_text(errno);
    }
    // mkdir's mode passed through the umask; the directory's is this one.
    if (::chmod(dir.c_str(), kPrivateDirectoryMode) != 0) {
      return dir + ": cannot set mode 0750: " + errno_text(errno);
    }
    if (::lstat(dir.c_str(), &st) != 0) return dir + ": " + errno_text(errno);
  }
  if (!S_ISDIR(st.st_mode)) return dir + ": exists and is not a directory";
  if (st.st_uid != ::geteuid()) {
    return dir + ": owned by uid " + std::to_string(st.st_uid) + ", not this service's uid " +
           std::to_string(::geteuid()) + "; refusing a socket directory another user controls";
  }
  if ((st.st_mode & 0007) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return dir + ": mode " + mode +
           " lets other users in; the socket directory must be 0750 or 0770 (chmod o-rwx)";
  }
  return std::nullopt;
}

}  // namespace common
