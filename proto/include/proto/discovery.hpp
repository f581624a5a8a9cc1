// How a participant of the cabin network finds the others: the RTPS standard's simple discovery
// (to everyone, or by unicast toward the hub's nodes only) or Fast DDS discovery servers, and the
// cabin's list of servers (docs/cabin-network.md "Discovery"). Pure: proto/dds.hpp maps it onto
// Fast DDS.
//
//   auto servers = proto::parse_discovery_servers("10.0.0.1:7611,10.0.0.2:7611", &why);
//   options.discovery = {.mode = proto::DiscoveryMode::kClient, .servers = *servers};
//   // a seat of a secured cabin: announces itself to the hub's nodes only
//   options.discovery = {.mode = proto::DiscoveryMode::kHubPeers, .servers = *servers,
//                        .server_id = proto::kNotListed};
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace proto {

// How a participant finds the others (docs/cabin-network.md "Discovery").
//   kSimple       the RTPS standard's: every participant announces itself to every other
//   (multicast,
//                 or the loopback profile's unicast peers); each one learns, and with DDS Security
//                 authenticates, all the others.
//   kServer       a Fast DDS discovery server: clients announce to it only, and it tells each one
//                 of the participants whose endpoints match its own (the hub; a second server).
//   kClient       a client of the servers: it learns only what they tell it (a seat).
//   kSuperClient  a client that is told of every participant (observers: dds-probe, displays).
//   kHubPeers     simple discovery (so DDS Security authenticates as with kSimple) by unicast
//                 toward the hub's nodes, the list `servers`. A listed node (server_id its entry:
//                 the hub, a backup) listens for announcements at its entry and otherwise runs
//                 simple discovery; an unlisted one (server_id kNotListed: a seat) announces
//                 itself to the listed nodes only and listens on unicast only, so it hears only
//                 the nodes that answer it: the hub's. Seats never hear each other's
//                 announcements, so they never discover or authenticate each other.
// Fast DDS 2.9 authenticates no participant discovered through a server (that came with 2.10),
// so the adapter refuses the server modes together with DDS Security (SecurityError); kHubPeers
// runs with it.
enum class DiscoveryMode : std::uint8_t { kSimple, kServer, kClient, kSuperClient, kHubPeers };
std::string_view to_string(DiscoveryMode mode);
std::optional<DiscoveryMode> parse_discovery_mode(std::string_view word);

// One discovery server of the cabin: where it listens. Its GUID prefix is Fast DDS's default for
// its id, the position in the cabin's list (get_server_client_default_guidPrefix, as
// ROS_DISCOVERY_SERVER does): every node reads the same list, so nobody writes a GUID.
struct DiscoveryServer {
  std::string address;     // IPv4, e.g. "10.0.0.1"; "127.0.0.1" on the loopback profile
  std::uint16_t port = 0;  // UDP
  bool operator==(const DiscoveryServer&) const = default;
};

struct Discovery {
  DiscoveryMode mode = DiscoveryMode::kSimple;
  // The cabin's servers, in id order (at most kMaxDiscoveryServers). A client announces to each
  // of them; a server listens at servers[server_id] and connects to the others.
  std::vector<DiscoveryServer> servers;
  // kServer: this participant's position in servers; kHubPeers: its position when it is one of
  // the hub's nodes, kNotListed when it is not (a seat).
  int server_id = 0;
};
constexpr int kMaxDiscoveryServers = 8;
constexpr int kNotListed = -1;

// "10.0.0.1:7611,10.0.0.2:7611" -> the list, or an empty optional with why in *error.
std::optional<std::vector<DiscoveryServer>> parse_discovery_servers(std::string_view text,
                                                                    std::string* error);
std::string format_discovery_servers(const std::vector<DiscoveryServer>& servers);
// A seat's discovery (seat-agent, cabin-seat-swarm): kSimple (servers ignored), kHubPeers (the
// hub's nodes; the seat is not one of them: kNotListed) or kClient (the servers), with `servers`
// as "address:port,...". An empty optional with why in *error ("needed with hub_peers", the
// list's fault) when the list is missing or bad, or the mode is not a seat's.
std::optional<Discovery> seat_discovery(DiscoveryMode mode, std::string_view servers,
                                        std::string* error);
// A listed node of the hub's that is not the hub (a crew display reading the seats' maps, a
// backup): kHubPeers at `entry` of `servers`, so every seat announces itself to it as to the hub.
// An empty optional with why in *error when the list is missing or bad, or entry is not in it.
std::optional<Discovery> listed_node_discovery(std::string_view servers, int entry,
                                               std::string* error);
// A port for server `index` of a cabin on `domain_id` that no participant of that domain uses:
// 7400 + 250 x domain + 200 + 2 x index (RTPS gives participant p ports +10 + 2p and +11 + 2p,
// so this holds up to 94 participants per host and domain). Tests and cabin-sim use it.
std::uint16_t default_discovery_port(int domain_id, int index);

}  // namespace proto
