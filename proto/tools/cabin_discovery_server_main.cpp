// cabin-discovery-server: a Fast DDS discovery server of the cabin and nothing else, on a node
// other than the hub's, so that new participants are still discovered while the hub (the first
// server) is down (docs/cabin-network.md "Discovery").
//
//   cabin-discovery-server --domain 0 --dds-profile cabin --insecure --server-id 1
//       --discovery-servers 10.20.0.1:7600,10.20.0.2:7602
//
// It listens at its entry of the cabin's list (the same list every node has) and connects to
// the other servers. Runs until SIGINT or SIGTERM. Exit codes: 0 stopped; 1 DDS refused it;
// 2 bad arguments; 5 neither --security nor --insecure, or DDS Security refused (Fast DDS 2.9
// has no secure discovery server).
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "common/version.hpp"
#include "proto/dds.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) { g_stop = true; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-discovery-server: a discovery server of the cabin network"};
  common::add_version_flag(app, "cabin-discovery-server");
  proto::ParticipantOptions o;
  o.name = "cabin-discovery-server";
  o.profiles_file = CABIN_DDS_PROFILES;
  o.discovery.mode = proto::DiscoveryMode::kServer;
  std::string profile = "loopback";
  std::string servers;
  bool insecure = false;
  app.add_option("--domain", o.domain_id, "DDS domain id of the cabin")
      ->check(CLI::Range(0, 232))
      ->required();
  app.add_option("--dds-profile", profile, "participant profile: loopback or cabin")
      ->check(CLI::IsMember({"loopback", "cabin"}));
  app.add_option("--profiles", o.profiles_file, "Fast DDS XML profiles");
  app.add_option("--discovery-servers", servers,
                 "the cabin's discovery servers, address:port,... in server-id order")
      ->required();
  app.add_option("--server-id", o.discovery.server_id, "this server's entry in the list")
      ->check(CLI::Range(0, proto::kMaxDiscoveryServers - 1))
      ->required();
  app.add_option("--security", o.security_dir,
                 "a node directory from cabin-pki (an observer's, crew-* or tech-*)");
  app.add_flag("--insecure", insecure, "join without DDS Security");
  CLI11_PARSE(app, argc, argv);

  std::string why;
  const auto list = proto::parse_discovery_servers(servers, &why);
  if (!list) {
    std::fprintf(stderr, "cabin-discovery-server: --discovery-servers: %s\n", why.c_str());
    return 2;
  }
  o.discovery.servers = *list;
  o.network = profile == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback;
  if (o.security_dir.empty() == !insecure) {
    std::fprintf(stderr, "cabin-discovery-server: give --security DIR or --insecure\n");
    return 5;
  }
  if (!o.security_dir.empty()) o.role = proto::Role::kObserver;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    proto::Participant participant(o);
    std::printf("cabin-discovery-server: server %d of %zu listening at %s on domain %d\n",
                o.discovery.server_id, list->size(),
                proto::format_discovery_servers({list->at(o.discovery.server_id)}).c_str(),
                o.domain_id);
    std::fflush(stdout);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  } catch (const proto::SecurityError& e) {
    std::fprintf(stderr, "cabin-discovery-server: %s\n", e.what());
    return 5;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cabin-discovery-server: %s\n", e.what());
    return 1;
  }
  return 0;
}
