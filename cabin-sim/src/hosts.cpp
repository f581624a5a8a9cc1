#include "cabin_sim/hosts.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace cabin_sim {
namespace {

constexpr std::size_t kMaxHosts = 1000;  // addresses 10.77.0.1 .. 10.77.3.232
constexpr std::string_view kSwitch = "switch";
constexpr std::string_view kNetnsDir = "/var/run/netns";

bool valid_host(std::string_view name) {
  return !name.empty() && name.size() <= 32 && name != kSwitch &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
         });
}

struct Ran {
  int status = -1;  // the exit code; -1: could not run
  std::string output;
};

// Runs argv to its end, with `input` on its standard input; stdout and stderr together.
Ran run(const Argv& argv, const std::string& input = {}) {
  int in[2];
  int out[2];
  if (::pipe2(in, O_CLOEXEC) != 0) return {-1, "pipe failed"};
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(in[0]);
    ::close(in[1]);
    return {-1, "pipe failed"};
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(in[0], STDIN_FILENO);
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(out[1], STDERR_FILENO);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  if (pid < 0) {
    ::close(in[1]);
    ::close(out[0]);
    return {-1, "fork failed"};
  }
  (void)!::write(in[1], input.data(), input.size());
  ::close(in[1]);
  Ran ran;
  char chunk[512];
  for (ssize_t n; (n = ::read(out[0], chunk, sizeof chunk)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    ran.output.append(chunk, static_cast<std::size_t>(n));
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ran.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (ran.status == 127) ran.output = argv[0] + ": not found (install iproute2 and nftables)";
  return ran;
}

std::string joined(const Argv& argv) {
  std::string text;
  for (const std::string& a : argv) text += (text.empty() ? "" : " ") + a;
  return text;
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// Empty when it ran and exited 0, else the command and what it said.
std::string run_checked(const Argv& argv, const std::string& input = {}) {
  const Ran ran = run(argv, input);
  if (ran.status == 0) return {};
  std::string why = joined(argv) + ": " + trimmed(ran.output);
  if (ran.output.find("Operation not permitted") != std::string::npos ||
      ran.output.find("Permission denied") != std::string::npos) {
    why += " (needs root: CAP_NET_ADMIN)";
  }
  return why;
}

}  // namespace

HostCommands::HostCommands(std::vector<std::string> hosts, long run_id)
    : hosts_(std::move(hosts)), run_id_(run_id) {
  if (hosts_.empty() || hosts_.size() > kMaxHosts) {
    throw std::invalid_argument("a cabin has 1 to " + std::to_string(kMaxHosts) + " hosts");
  }
  for (const std::string& h : hosts_) {
    if (!valid_host(h)) throw std::invalid_argument("'" + h + "' is not a host name");
    if (std::count(hosts_.begin(), hosts_.end(), h) > 1) {
      throw std::invalid_argument("host '" + h + "' is named twice");
    }
  }
}

std::string HostCommands::prefix() const { return "cs" + std::to_string(run_id_) + "-"; }

std::string HostCommands::namespace_of(const std::string& host) const {
  return prefix() + (host == kSwitch ? std::string(kSwitch) : hosts_.at(index_of(host)));
}

std::size_t HostCommands::index_of(const std::string& host) const {
  const auto it = std::find(hosts_.begin(), hosts_.end(), host);
  if (it == hosts_.end()) throw std::invalid_argument("no host '" + host + "' in this cabin");
  return static_cast<std::size_t>(it - hosts_.begin());
}

std::string HostCommands::address_of(const std::string& host) const {
  const std::size_t n = index_of(host) + 1;  // .0.0 is the network
  return "10.77." + std::to_string(n / 250) + "." + std::to_string(n % 250 + (n >= 250 ? 1 : 0));
}

std::string HostCommands::port_of(const std::string& host) const {
  return "h" + std::to_string(index_of(host));
}

std::vector<Argv> HostCommands::create() const {
  const std::string sw = namespace_of(std::string(kSwitch));
  std::vector<Argv> out = {{"ip", "netns", "add", sw},
                           {"ip", "-n", sw, "link", "add", "br0", "type", "bridge"},
                           {"ip", "-n", sw, "link", "set", "br0", "up"}};
  for (const std::string& host : hosts_) {
    const std::string ns = namespace_of(host);
    const std::string port = port_of(host);
    out.push_back({"ip", "netns", "add", ns});
    out.push_back({"ip", "link", "add", port, "netns", sw, "type", "veth", "peer", "name", "eth0",
                   "netns", ns});
    out.push_back({"ip", "-n", sw, "link", "set", port, "master", "br0", "up"});
    out.push_back({"ip", "-n", ns, "addr", "add", address_of(host) + "/16", "dev", "eth0"});
    out.push_back({"ip", "-n", ns, "link", "set", "eth0", "up"});
    out.push_back({"ip", "-n", ns, "link", "set", "lo", "up"});
    // DDS discovery is multicast: it leaves by the cabin's link, the only one there is.
    out.push_back({"ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0"});
  }
  return out;
}

std::vector<Argv> HostCommands::destroy() const {
  std::vector<Argv> out;
  for (const std::string& host : hosts_) out.push_back({"ip", "netns", "del", namespace_of(host)});
  out.push_back({"ip", "netns", "del", namespace_of(std::string(kSwitch))});
  return out;
}

Argv HostCommands::exec_prefix(const std::string& host) const {
  return {"ip", "netns", "exec", namespace_of(host)};
}

Argv HostCommands::set_link(const std::string& host, bool up) const {
  return {"ip",
          "-n",
          namespace_of(std::string(kSwitch)),
          "link",
          "set",
          port_of(host),
          up ? "up" : "down"};
}

Argv HostCommands::loss_command(const std::string& host) const {
  return {"ip", "netns", "exec", namespace_of(host), "nft", "-f", "-"};
}

std::string HostCommands::loss_ruleset(double fraction) const {
  // Replaces the table each time (created empty first, so the delete always finds it).
  std::string rules = "table inet cabin_loss {}\ndelete table inet cabin_loss\n";
  const long per_mille = std::lround(std::clamp(fraction, 0.0, 1.0) * 1000.0);
  if (per_mille == 0) return rules;
  const std::string drop = "numgen random mod 1000 < " + std::to_string(per_mille) + " drop\n";
  rules +=
      "table inet cabin_loss {\n"
      "  chain in { type filter hook input priority 0; policy accept; " +
      drop +
      "  }\n"
      "  chain out { type filter hook output priority 0; policy accept; " +
      drop + "  }\n}\n";
  return rules;
}

std::vector<std::string> stale_namespaces(const std::vector<std::string>& names) {
  std::vector<std::string> stale;
  for (const std::string& name : names) {
    if (name.rfind("cs", 0) != 0) continue;
    const std::size_t dash = name.find('-');
    if (dash == std::string::npos || dash == 2) continue;
    const std::string digits = name.substr(2, dash - 2);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    const long pid = std::stol(digits);
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) stale.push_back(name);
  }
  return stale;
}

std::vector<std::string> list_namespaces() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(kNetnsDir, ec)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::variant<NetnsCabin, std::string> NetnsCabin::create(std::vector<std::string> hosts) {
  for (const std::string& stale : stale_namespaces(list_namespaces())) {
    (void)run({"ip", "netns", "del", stale});
  }
  HostCommands commands(std::move(hosts), static_cast<long>(::getpid()));
  NetnsCabin cabin(commands);
  for (const Argv& argv : commands.create()) {
    if (std::string why = run_checked(argv); !why.empty()) return why;  // cabin removes it
  }
  return cabin;
}

NetnsCabin::NetnsCabin(NetnsCabin&& other) noexcept
    : commands_(std::move(other.commands_)), owned_(other.owned_) {
  other.owned_ = false;
}

NetnsCabin::~NetnsCabin() { (void)remove(); }

std::vector<std::string> NetnsCabin::remove() {
  std::vector<std::string> left;
  if (!owned_) return left;
  owned_ = false;
  const std::vector<std::string> present = list_namespaces();
  for (const Argv& argv : commands_.destroy()) {
    const std::string& ns = argv.back();
    if (!std::binary_search(present.begin(), present.end(), ns)) continue;  // never made
    if (!run_checked(argv).empty()) left.push_back(ns);
  }
  return left;
}

Argv NetnsCabin::exec_prefix(const std::string& host) const {
  Argv argv = commands_.exec_prefix(host);
  std::string path = "/usr/sbin/ip";  // iproute2 on Debian
  if (const char* env = std::getenv("PATH")) {
    std::string dirs = env;
    for (std::size_t start = 0; start <= dirs.size();) {
      const std::size_t end = std::min(dirs.find(':', start), dirs.size());
      const std::string candidate = dirs.substr(start, end - start) + "/ip";
      if (::access(candidate.c_str(), X_OK) == 0) {
        path = candidate;
        break;
      }
      start = end + 1;
    }
  }
  argv[0] = path;
  return argv;
}

std::string NetnsCabin::set_link(const std::string& host, bool up) const {
  return run_checked(commands_.set_link(host, up));
}

std::string NetnsCabin::set_loss(const std::string& host, double fraction) const {
  return run_checked(commands_.loss_command(host), commands_.loss_ruleset(fraction));
}

}  // namespace cabin_sim
