// cabin-sim --panel HOST:PORT: cabin-panel beside the simulated cabin, so a person can watch the
// flight in a browser as the crew would. Made in the work directory: a self-signed certificate
// for HOST (openssl), an accounts file with one demo crew account (cabin-panel add-user, a random
// password), and panel.json naming the URL and that login. The panel reads the seats' pressure
// maps as the cabin's crew node crew-1 (or without DDS Security with --insecure).
#include <arpa/inet.h>
#include <sys/wait.h>

#include <fstream>
#include <regex>
#include <stdexcept>
#include <thread>

#include "cabin.hpp"
#include "common/files.hpp"
#include "common/hex.hpp"

namespace cabin_sim::detail {
namespace {

constexpr auto kToolLimit = std::chrono::seconds(30);
constexpr auto kPanelStartLimit = std::chrono::seconds(30);
constexpr const char* kDemoUser = "demo-crew";
constexpr std::size_t kPasswordBytes = 9;  // 18 hex digits

// Runs a short tool to its end (bounded); throws with its log when it fails.
void run_tool(Process& p, const std::string& what) {
  const auto deadline = Clock::now() + kToolLimit;
  while (p.running() && Clock::now() < deadline) std::this_thread::sleep_for(milliseconds(20));
  if (p.running() || !p.exit_status() || !WIFEXITED(*p.exit_status()) ||
      WEXITSTATUS(*p.exit_status()) != 0) {
    throw std::runtime_error(what + ": " + p.death_report());
  }
}

std::string random_password() {
  std::ifstream in("/dev/urandom", std::ios::binary);
  std::string bytes(kPasswordBytes, '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) {
    throw std::runtime_error("--panel: cannot read /dev/urandom");
  }
  return common::to_hex(bytes);
}

bool is_ipv4(const std::string& host) {
  in_addr a{};
  return ::inet_pton(AF_INET, host.c_str(), &a) == 1;
}

}  // namespace

PanelAddress parse_panel_address(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    throw std::runtime_error("--panel: '" + text + "' is not HOST:PORT");
  }
  PanelAddress a{.host = text.substr(0, colon), .port = 0};
  try {
    const int port = std::stoi(text.substr(colon + 1));
    if (port < 0 || port > 65535) throw std::out_of_range("port");
    a.port = static_cast<std::uint16_t>(port);
  } catch (const std::exception&) {
    throw std::runtime_error("--panel: '" + text + "': the port must be 0..65535");
  }
  if (!is_ipv4(a.host))
    throw std::runtime_error("--panel: '" + a.host + "' is not an IPv4 address");
  return a;
}

void Cabin::start_panel() {
  const PanelAddress at = parse_panel_address(o_.panel);
  const std::string cert = dir_ + "/panel.crt";
  const std::string key = dir_ + "/panel.key";
  Process openssl({o_.binaries.openssl, "req", "-x509", "-newkey", "ec", "-pkeyopt",
                   "ec_paramgen_curve:P-256", "-nodes", "-keyout", key, "-out", cert, "-days", "7",
                   "-subj", "/CN=" + at.host, "-addext", "subjectAltName=IP:" + at.host},
                  dir_ + "/panel-cert.log");
  run_tool(openssl, "--panel: openssl could not make the panel's certificate");

  const std::string accounts = dir_ + "/panel-users";
  const std::string password = random_password();
  Process add({o_.binaries.cabin_panel, "add-user", "--accounts", accounts, "--user", kDemoUser,
               "--role", "crew"},
              dir_ + "/panel-add-user.log", /*stdin_pipe=*/true);
  add.write_line(password);
  run_tool(add, "--panel: cabin-panel add-user failed");

  std::vector<std::string> argv{o_.binaries.cabin_panel,
                                "serve",
                                "--address",
                                at.host,
                                "--port",
                                std::to_string(at.port),
                                "--cert",
                                cert,
                                "--key",
                                key,
                                "--accounts",
                                accounts,
                                "--control-socket",
                                hub_socket_,
                                "--seat-map",
                                seat_map_,
                                "--db",
                                db_,
                                "--domain",
                                std::to_string(domain_),
                                "--profiles",
                                o_.binaries.dds_profiles,
                                "--dds-profile",
                                dds_profile()};
  if (o_.insecure) {
    argv.emplace_back("--dds-insecure");
  } else {
    argv.emplace_back("--dds-security");
    argv.push_back(security_dir_of("crew-1"));
  }
  panel_ = std::make_unique<Process>(std::move(argv), dir_ + "/panel.log");
  pids_.push_back(panel_->pid());

  const std::regex ready(R"("event":"ready".*"port":(\d+))");
  const auto deadline = Clock::now() + kPanelStartLimit;
  std::smatch m;
  std::string log;
  while (Clock::now() < deadline) {
    log = common::read_file(panel_->log_path()).value_or("");
    if (std::regex_search(log, m, ready)) break;
    if (!panel_->running()) break;
    std::this_thread::sleep_for(milliseconds(50));
  }
  if (m.empty()) throw std::runtime_error("cabin-panel did not start: " + death_of(*panel_));
  const std::string url = "https://" + at.host + ":" + m[1].str() + "/";
  const json panel = {
      {"url", url},           {"user", kDemoUser},
      {"password", password}, {"role", "crew"},
      {"certificate", cert},  {"log", panel_->log_path()},
      {"pid", panel_->pid()}, {"dds", o_.insecure ? "insecure" : security_dir_of("crew-1")}};
  if (auto error = common::write_file_atomically(dir_ + "/panel.json", panel.dump(2) + "\n")) {
    throw std::runtime_error("--panel: " + *error);
  }
  event("the crew's panel at " + url + " (login in " + dir_ + "/panel.json)");
}

}  // namespace cabin_sim::detail
