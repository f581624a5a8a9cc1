#include "proto/discovery.hpp"

#include <arpa/inet.h>

#include <charconv>

namespace proto {

std::string_view to_string(DiscoveryMode mode) {
  switch (mode) {
    case DiscoveryMode::kSimple:
      return "simple";
    case DiscoveryMode::kServer:
      return "server";
    case DiscoveryMode::kClient:
      return "client";
    case DiscoveryMode::kSuperClient:
      return "super-client";
    case DiscoveryMode::kHubPeers:
      return "hub_peers";
  }
  return "?";
}

std::optional<DiscoveryMode> parse_discovery_mode(std::string_view word) {
  for (const DiscoveryMode mode :
       {DiscoveryMode::kSimple, DiscoveryMode::kServer, DiscoveryMode::kClient,
        DiscoveryMode::kSuperClient, DiscoveryMode::kHubPeers}) {
    if (word == to_string(mode)) return mode;
  }
  return std::nullopt;
}

std::optional<std::vector<DiscoveryServer>> parse_discovery_servers(std::string_view text,
                                                                    std::string* error) {
  const auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = why;
    return std::nullopt;
  };
  std::vector<DiscoveryServer> out;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
    const std::size_t colon = item.rfind(':');
    if (colon == std::string_view::npos || colon == 0) {
      return fail("'" + std::string(item) + "' is not address:port");
    }
    DiscoveryServer server{std::string(item.substr(0, colon)), 0};
    const std::string_view port = item.substr(colon + 1);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc{} || end != port.data() + port.size() || value == 0 || value > 65535) {
      return fail("'" + std::string(item) + "': the port must be 1..65535");
    }
    in_addr parsed{};
    if (::inet_pton(AF_INET, server.address.c_str(), &parsed) != 1) {
      return fail("'" + std::string(item) + "': the address must be IPv4 (10.0.0.1)");
    }
    server.port = static_cast<std::uint16_t>(value);
    out.push_back(std::move(server));
  }
  if (out.size() > static_cast<std::size_t>(kMaxDiscoveryServers)) {
    return fail("at most " + std::to_string(kMaxDiscoveryServers) + " servers");
  }
  return out;
}

std::string format_discovery_servers(const std::vector<DiscoveryServer>& servers) {
  std::string out;
  for (const DiscoveryServer& server : servers) {
    if (!out.empty()) out += ',';
    out += server.address + ":" + std::to_string(server.port);
  }
  return out;
}

std::optional<Discovery> seat_discovery(DiscoveryMode mode, std::string_view servers,
                                        std::string* error) {
  Discovery out;
  if (mode == DiscoveryMode::kSimple) return out;
  if (mode != DiscoveryMode::kHubPeers && mode != DiscoveryMode::kClient) {
    if (error != nullptr)
      *error = "a seat runs simple, hub_peers or client, not " + std::string(to_string(mode));
    return std::nullopt;
  }
  std::string why;
  const auto list = parse_discovery_servers(servers, &why);
  if (!list || list->empty()) {
    if (error != nullptr) *error = list ? "needed with " + std::string(to_string(mode)) : why;
    return std::nullopt;
  }
  out.mode = mode;
  out.servers = *list;
  if (mode == DiscoveryMode::kHubPeers) out.server_id = kNotListed;
  return out;
}

std::optional<Discovery> listed_node_discovery(std::string_view servers, int entry,
                                               std::string* error) {
  std::string why;
  const auto list = parse_discovery_servers(servers, &why);
  if (!list || list->empty()) {
    if (error != nullptr) *error = list ? "needed with hub_peers" : why;
    return std::nullopt;
  }
  if (entry < 0 || static_cast<std::size_t>(entry) >= list->size()) {
    if (error != nullptr) {
      *error = "entry " + std::to_string(entry) + " is not one of the " +
               std::to_string(list->size()) + " listed nodes";
    }
    return std::nullopt;
  }
  return Discovery{.mode = DiscoveryMode::kHubPeers, .servers = *list, .server_id = entry};
}

std::uint16_t default_discovery_port(int domain_id, int index) {
  constexpr int kPortBase = 7400;
  constexpr int kDomainGain = 250;
  constexpr int kPastParticipants = 200;  // above the unicast ports of participants 0..94
  return static_cast<std::uint16_t>(kPortBase + kDomainGain * domain_id + kPastParticipants +
                                    2 * index);
}

}  // namespace proto
