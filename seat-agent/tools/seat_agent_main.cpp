// seat-agent: one per seat. Reads the seat's boards, runs sensing -> control -> safety at the
// board's rate and sends the supervisor's command back; local control and status on a Unix
// socket and a status file (docs/seat-agent.md).
//
//   seat-agent --seat-id 12C --device /dev/ttyUSB0 --protocol v1 [--config FILE]
//              [--baud N] [--control-socket PATH] [--status-file PATH] [--domain N]
//              [--security DIR | --insecure]
//   seat-agent --print-config            # the built-in defaults as a config file
//   seat-agent --print-config-reference  # every key as a Markdown table (docs/seat-agent.md)
//   seat-agent --check-config FILE ...   # validate (with the other options) and exit
//
// Exit codes: 0 stopped cleanly (SIGINT/SIGTERM), 1 bad configuration or start-up failure,
// 5 the security files are unusable (missing, expired, foreign, another seat's), CLI11's codes
// for bad arguments.
#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "agent/agent_config.hpp"
#include "agent_runtime/agent_log.hpp"
#include "agent_runtime/agent_runtime.hpp"
#include "common/version.hpp"
#include "proto/dds.hpp"

int main(int argc, char** argv) {
  namespace fb = firmware_bridge;
  CLI::App app{"seat-agent: the seat's sensing, lumbar control and safety loop"};
  common::add_version_flag(app, "seat-agent");
  std::string config_file, seat_id, device, protocol_name, control_socket, status_file;
  std::string log_format, log_level, security_dir, discovery, discovery_servers;
  bool insecure = false;
  std::uint32_t baud = 0;
  int domain = -1;
  bool print_config = false, print_reference = false, check_config = false;
  app.add_option("--config", config_file, "JSON configuration file (default: built-in)");
  app.add_option("--seat-id", seat_id, "seat id, e.g. 12C (overrides seat_id)");
  app.add_option("--device", device, "serial device or pseudo-terminal (overrides device)");
  app.add_option("--protocol", protocol_name, "thesis or v1 (overrides protocol)")
      ->check(CLI::IsMember({"thesis", "v1"}));
  app.add_option("--baud", baud, "line rate (overrides baud; default: the protocol's)");
  app.add_option("--control-socket", control_socket, "overrides paths.control_socket");
  app.add_option("--domain", domain, "DDS domain id of the cabin (overrides cabin.domain_id)")
      ->check(CLI::Range(0, 232));
  app.add_option("--security", security_dir,
                 "the seat's node directory from cabin-pki (overrides cabin.security_dir)");
  app.add_flag("--insecure", insecure,
               "join the cabin network without DDS Security (tests and comparisons only)");
  app.add_option("--discovery", discovery,
                 "simple, hub_peers or client (overrides cabin.discovery)")
      ->check(CLI::IsMember({"simple", "hub_peers", "client"}));
  app.add_option("--discovery-servers", discovery_servers,
                 "the hub's nodes (hub_peers) or the discovery servers (client), "
                 "address:port,... (overrides cabin.discovery_servers)");
  app.add_option("--status-file", status_file, "overrides paths.status_file ('' for none)");
  app.add_option("--log-format", log_format, "json or text (overrides logging.format)")
      ->check(CLI::IsMember({"json", "text"}));
  app.add_option("--log-level", log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.add_flag("--print-config", print_config, "print the built-in defaults and exit");
  app.add_flag("--print-config-reference", print_reference,
               "print every configuration key as a Markdown table and exit");
  app.add_flag("--check-config", check_config, "validate the configuration and exit");
  CLI11_PARSE(app, argc, argv);

  if (print_config) {
    std::cout << seat_agent::default_agent_config_json();
    return 0;
  }
  if (print_reference) {
    std::cout << seat_agent::agent_config_reference_markdown();
    return 0;
  }
  try {
    seat_agent::AgentConfig config = config_file.empty()
                                         ? seat_agent::AgentConfig{}
                                         : seat_agent::load_agent_config(config_file);
    if (!seat_id.empty()) config.seat_id = seat_id;
    if (!device.empty()) config.device = device;
    if (!protocol_name.empty()) config.protocol = *fb::parse_protocol(protocol_name);
    if (baud != 0) config.baud = baud;
    if (!control_socket.empty()) config.paths.control_socket = control_socket;
    if (domain >= 0) config.cabin.domain_id = domain;
    if (!security_dir.empty()) config.cabin.security_dir = security_dir;
    config.cabin.insecure = insecure;
    if (!discovery.empty()) {
      config.cabin.discovery = discovery == "client"      ? seat_agent::CabinDiscovery::kClient
                               : discovery == "hub_peers" ? seat_agent::CabinDiscovery::kHubPeers
                                                          : seat_agent::CabinDiscovery::kSimple;
    }
    if (!discovery_servers.empty()) config.cabin.discovery_servers = discovery_servers;
    if (app.count("--status-file") != 0) config.paths.status_file = status_file;
    if (!log_format.empty()) {
      config.logging.format =
          log_format == "text" ? seat_agent::LogFormat::kText : seat_agent::LogFormat::kJson;
    }
    if (!log_level.empty()) config.logging.level = *seat_agent::parse_log_level(log_level);
    config.validate(config_file.empty() ? "command line" : config_file);
    if (check_config) {
      std::printf("seat-agent: %s: configuration valid\n", config.origin.c_str());
      return 0;
    }

    std::signal(SIGPIPE, SIG_IGN);  // a control client that hangs up is not our death
    boost::asio::io_context io;
    seat_agent::AgentLog log(config.seat_id, config.logging);
    seat_agent::AgentRuntime runtime(io, config, log);
    runtime.start();
    io.run();
    return 0;
  } catch (const proto::SecurityError& error) {
    std::fprintf(stderr, "seat-agent: refused to join the cabin: %s\n", error.what());
    return 5;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seat-agent: %s\n", error.what());
    return 1;
  }
}
