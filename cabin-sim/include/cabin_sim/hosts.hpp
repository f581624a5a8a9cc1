// The cabin's hosts as Linux network namespaces: the hub and each seat on a computer of its own,
// joined by a switch (a bridge in a namespace of its own), with addresses from 10.77.0.0/16 that
// exist only inside those namespaces. Nothing is added to the machine's own namespace, so
// deleting the namespaces removes everything; a run's namespaces carry its process id
// ("cs<pid>-hub", "cs<pid>-seat-12C", "cs<pid>-switch"), so a later run removes what a killed one
// left. Needs CAP_NET_ADMIN (root).
//
//   auto made = cabin_sim::NetnsCabin::create({"hub", "seat-1A", "seat-1B"});
//   if (auto* why = std::get_if<std::string>(&made)) fail(*why);       // "needs root: ..."
//   cabin_sim::NetnsCabin& hosts = std::get<cabin_sim::NetnsCabin>(made);
//   spawn(hosts.exec_prefix("seat-1A") + argv);                         // ip netns exec ...
//   hosts.set_loss("hub", 0.05);  hosts.set_link("seat-1A", false);     // faults on the wire
//
// HostCommands is the pure part (which commands, which names and addresses); NetnsCabin runs
// them with `ip` and `nft` (iproute2, nftables) and says which one failed and why.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace cabin_sim {

using Argv = std::vector<std::string>;

class HostCommands {
 public:
  // hosts: names of [a-z0-9-], at most 1000 of them; run_id: the run's process id.
  HostCommands(std::vector<std::string> hosts, long run_id);

  std::string prefix() const;                               // "cs<pid>-"
  std::string namespace_of(const std::string& host) const;  // "cs<pid>-<host>"
  std::string address_of(const std::string& host) const;    // "10.77.0.1", in hosts' order
  const std::vector<std::string>& hosts() const { return hosts_; }

  std::vector<Argv> create() const;   // the switch, then each host: namespace, link, address
  std::vector<Argv> destroy() const;  // every namespace (their links go with them)
  Argv exec_prefix(const std::string& host) const;        // ip netns exec <ns>
  Argv set_link(const std::string& host, bool up) const;  // the host's switch port
  // The host drops `fraction` of the packets it sends and of those it receives, at random
  // (nftables numgen); 0 removes the rule. The ruleset goes to `nft -f -` on standard input.
  Argv loss_command(const std::string& host) const;
  std::string loss_ruleset(double fraction) const;

 private:
  std::size_t index_of(const std::string& host) const;  // throws std::invalid_argument
  std::string port_of(const std::string& host) const;   // "h<index>" in the switch namespace

  std::vector<std::string> hosts_;
  long run_id_;
};

// Namespaces left by runs whose process is gone ("cs<pid>-..." with no process <pid>).
std::vector<std::string> stale_namespaces(const std::vector<std::string>& names);

class NetnsCabin {
 public:
  // Removes stale namespaces of earlier runs, then makes these hosts. The error says which
  // command failed and its message; "needs root (CAP_NET_ADMIN)" when the kernel refused.
  static std::variant<NetnsCabin, std::string> create(std::vector<std::string> hosts);
  ~NetnsCabin();  // removes every namespace it made
  NetnsCabin(NetnsCabin&& other) noexcept;
  NetnsCabin& operator=(NetnsCabin&&) = delete;
  NetnsCabin(const NetnsCabin&) = delete;
  NetnsCabin& operator=(const NetnsCabin&) = delete;

  const HostCommands& commands() const { return commands_; }
  // ip netns exec <ns>, with ip's absolute path (for callers that exec without a PATH search).
  Argv exec_prefix(const std::string& host) const;
  std::string address_of(const std::string& host) const { return commands_.address_of(host); }
  // Empty when done, else why not.
  std::string set_link(const std::string& host, bool up) const;
  std::string set_loss(const std::string& host, double fraction) const;
  // Removes the namespaces now (the destructor does it too); the names it could not remove.
  std::vector<std::string> remove();

 private:
  explicit NetnsCabin(HostCommands commands) : commands_(std::move(commands)) {}
  HostCommands commands_;
  bool owned_ = true;
};

// The namespaces on this machine (`ip netns list`), names only.
std::vector<std::string> list_namespaces();

}  // namespace cabin_sim
