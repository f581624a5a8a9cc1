#include "fleet/local_postgres.hpp"

#include <fcntl.h>
#include <ftw.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "fleet/pg.hpp"

extern char** environ;

namespace fleet {

namespace {

constexpr const char* kSetpriv = "/usr/bin/setpriv";
constexpr const char* kSuperuser = "fleet";
constexpr std::chrono::milliseconds kPoll{20};
constexpr int kPortAttempts = 3;  // another process may take the free port before the server

struct Identity {
  uid_t uid = 65534;
  gid_t gid = 65534;
};

// nobody, by name where the system has it.
Identity unprivileged() {
  Identity id;
  if (const passwd* pw = ::getpwnam("nobody"); pw != nullptr) {
    id.uid = pw->pw_uid;
    id.gid = pw->pw_gid;
  }
  return id;
}

// argv, behind setpriv when root: initdb and postgres refuse to run as root.
std::vector<std::string> as_server_user(std::vector<std::string> argv) {
  if (::geteuid() != 0) return argv;
  const Identity id = unprivileged();
  std::vector<std::string> out = {kSetpriv, "--reuid=" + std::to_string(id.uid),
                                  "--regid=" + std::to_string(id.gid), "--clear-groups", "--"};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

Result<pid_t> spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    return Error{ErrorCode::kInternal, "start " + argv[0] + ": " + std::strerror(rc)};
  }
  return pid;
}

// true once pid has exited (reaped, with its status in *status).
bool exited(pid_t pid, int* status) { return ::waitpid(pid, status, WNOHANG) == pid; }

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A loopback port nothing listens on now.
Result<int> free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{ErrorCode::kInternal, std::string("socket: ") + std::strerror(errno)};
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  ::close(fd);
  if (!ok) return Error{ErrorCode::kInternal, std::string("bind: ") + std::strerror(errno)};
  return static_cast<int>(ntohs(address.sin_port));
}

int remove_entry(const char* path, const struct stat*, int, FTW*) { return ::remove(path); }

}  // namespace

Result<LocalPostgres> LocalPostgres::start(const LocalPostgresOptions& options) {
  std::string pattern = "/tmp/fleet-pg-XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) {
    return Error{ErrorCode::kInternal, std::string("mkdtemp: ") + std::strerror(errno)};
  }
  LocalPostgres server(pattern, options);
  if (::geteuid() == 0) {
    const Identity id = unprivileged();
    if (::chown(server.dir_.c_str(), id.uid, id.gid) != 0) {
      return Error{ErrorCode::kInternal,
                   "chown " + server.dir_ + " to nobody: " + std::strerror(errno)};
    }
  }
  if (Status s = server.init(); !s.ok()) return s.error();
  Status launched;
  for (int attempt = 0; attempt < kPortAttempts; ++attempt) {
    launched = server.launch();
    if (launched.ok()) return server;
  }
  return launched.error();
}

Status LocalPostgres::init() {
  const std::string log_path = dir_ + "/initdb.log";
  Result<pid_t> pid = spawn(
      as_server_user({options_.bin_dir + "/initdb", "-D", dir_ + "/data", "-U", kSuperuser, "-A",
                      "trust", "-E", "UTF8", "--locale=C", "--no-sync", "--no-instructions"}),
      log_path);
  if (!pid.ok()) return pid.status();
  const auto deadline = std::chrono::steady_clock::now() + options_.start_timeout;
  int status = 0;
  while (!exited(*pid, &status)) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(*pid, SIGKILL);
      ::waitpid(*pid, &status, 0);
      return Error{ErrorCode::kInternal, "initdb in " + dir_ + " took longer than " +
                                             std::to_string(options_.start_timeout.count()) +
                                             " ms"};
    }
    std::this_thread::sleep_for(kPoll);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return Error{ErrorCode::kInternal, "initdb in " + dir_ + " failed: " + read_all(log_path)};
  }
  return {};
}

Status LocalPostgres::launch() {
  Result<int> port = free_port();
  if (!port.ok()) return port.status();
  port_ = *port;
  std::vector<std::string> argv = {options_.bin_dir + "/postgres",
                                   "-D",
                                   dir_ + "/data",
                                   "-k",
                                   dir_,
                                   "-p",
                                   std::to_string(port_),
                                   "-c",
                                   "listen_addresses=127.0.0.1",
                                   "-c",
                                   "max_connections=40",
                                   "-c",
                                   "shared_buffers=64MB"};
  if (!options_.durable) {
    for (const char* setting : {"fsync=off", "synchronous_commit=off", "full_page_writes=off"}) {
      argv.insert(argv.end(), {"-c", setting});
    }
  }
  Result<pid_t> pid = spawn(as_server_user(argv), dir_ + "/postgres.log");
  if (!pid.ok()) return pid.status();
  pid_ = *pid;
  const std::string probe = conninfo() + " connect_timeout=2";
  const auto deadline = std::chrono::steady_clock::now() + options_.start_timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (exited(pid_, &status)) {
      pid_ = -1;
      return Error{ErrorCode::kInternal,
                   "postgres on port " + std::to_string(port_) + " exited: " + log()};
    }
    if (PQping(probe.c_str()) == PQPING_OK) return {};
    std::this_thread::sleep_for(kPoll);
  }
  const std::string so_far = log();
  stop();
  return Error{ErrorCode::kUnreachable, "postgres did not accept connections within " +
                                            std::to_string(options_.start_timeout.count()) +
                                            " ms: " + so_far};
}

LocalPostgres::LocalPostgres(LocalPostgres&& other) noexcept
    : dir_(std::exchange(other.dir_, std::string())),
      options_(other.options_),
      port_(other.port_),
      pid_(std::exchange(other.pid_, -1)) {}

LocalPostgres::~LocalPostgres() { stop(); }

std::string LocalPostgres::conninfo(std::string_view dbname) const {
  return "host=" + dir_ + " port=" + std::to_string(port_) + " user=" + kSuperuser +
         " dbname=" + std::string(dbname);
}

std::string LocalPostgres::tcp_conninfo(std::string_view dbname) const {
  return "host=127.0.0.1 port=" + std::to_string(port_) + " user=" + kSuperuser +
         " dbname=" + std::string(dbname);
}

Status LocalPostgres::create_database(std::string_view name) {
  bool ok = !name.empty() && name.size() <= 63;
  for (char c : name) ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
  if (!ok) {
    return Error{ErrorCode::kInvalidArgument,
                 "database name \"" + std::string(name) + "\": expected [a-z0-9_]{1,63}"};
  }
  Result<pg::Connection> db = pg::Connection::connect(conninfo());
  if (!db.ok()) return db.status();
  // CREATE DATABASE takes no parameters; the name was checked above.
  return db->exec("CREATE DATABASE " + std::string(name), "create database").status();
}

std::string LocalPostgres::log() const { return read_all(dir_ + "/postgres.log"); }

void LocalPostgres::stop() {
  if (pid_ > 0) {
    ::kill(pid_, SIGINT);  // fast shutdown: ends the connections, writes a checkpoint
    const auto deadline = std::chrono::steady_clock::now() + options_.stop_timeout;
    int status = 0;
    bool gone = false;
    while (!(gone = exited(pid_, &status)) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(kPoll);
    }
    if (!gone) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
    }
    pid_ = -1;
  }
  if (!dir_.empty()) {
    ::nftw(dir_.c_str(), remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    dir_.clear();
  }
}

}  // namespace fleet
