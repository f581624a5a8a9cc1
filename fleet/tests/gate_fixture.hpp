// The gate link's tests: a PostgreSQL server of the test's own, a throwaway PKI in a directory
// of the test's own (the airline's aircraft CA with C-GSEA's and C-FTJP's certificates, the
// ground CA with the fleet server's, and an impostor CA of the same name with its own C-GSEA),
// and fleet-server processes started from the build tree, stopped by their PID.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/files.hpp"
#include "fleet/fleet_store.hpp"
#include "fleet/https_client.hpp"
#include "fleet/local_postgres.hpp"
#include "fleet_test_support.hpp"
#include "pki/authority.hpp"
#include "test_support/child_process.hpp"

namespace fleet_test {

inline constexpr const char* kGroundName = "fleet.ground";
inline constexpr const char* kOtherAircraft = "C-FTJP";

class GatePki {
 public:
  GatePki() {
    dir_ = "/tmp/gate-pki-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++);
    std::filesystem::create_directories(dir_);
    validity_ = pki::Validity::days_from(pki::Clock::now(), 30);
    const auto& validity = validity_;
    aircraft_ca_ = pki::make_authority("aircraft-ca", "airline", validity);
    const auto& aircraft_ca = aircraft_ca_;
    const auto ground_ca = pki::make_authority("ground-ca", "airline", validity);
    const auto impostor_ca = pki::make_authority("aircraft-ca", "airline", validity);
    write("aircraft-ca.pem", aircraft_ca.certificate_pem);
    write("ground-ca.pem", ground_ca.certificate_pem);
    write_pair("ground", pki::issue_certificate(ground_ca, kGroundName, "airline", validity));
    write_pair(kAircraft, pki::issue_certificate(aircraft_ca, kAircraft, "airline", validity));
    write_pair(kOtherAircraft,
               pki::issue_certificate(aircraft_ca, kOtherAircraft, "airline", validity));
    write_pair("impostor", pki::issue_certificate(impostor_ca, kAircraft, "airline", validity));
  }
  ~GatePki() { std::filesystem::remove_all(dir_); }
  GatePki(const GatePki&) = delete;
  GatePki& operator=(const GatePki&) = delete;

  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  // The TLS files of `who` (an aircraft id, or "impostor"); "" for a client without any.
  fleet::TlsFiles client(const std::string& who) const {
    fleet::TlsFiles files{.peer_ca_path = path("ground-ca.pem")};
    if (!who.empty()) {
      files.certificate_path = path(who + ".pem");
      files.private_key_path = path(who + ".key");
    }
    return files;
  }

  // Another aircraft's certificate from the airline's CA (client("<id>") then finds it).
  void add_aircraft(const std::string& aircraft_id) {
    write_pair(aircraft_id,
               pki::issue_certificate(aircraft_ca_, aircraft_id, "airline", validity_));
  }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  void write(const std::string& name, const std::string& text) const {
    if (auto e = common::write_file_atomically(path(name), text)) throw std::runtime_error(*e);
  }
  void write_pair(const std::string& name, const pki::KeyedCertificate& c) const {
    write(name + ".pem", c.certificate_pem);
    write(name + ".key", c.private_key_pem);
  }
  std::string dir_;
  pki::Validity validity_{};
  pki::KeyedCertificate aircraft_ca_{};
};

// fleet-server's arguments for the test's PKI and database, its port written to port_file.
inline std::vector<std::string> fleet_server_argv(const GatePki& pki, const std::string& conninfo,
                                                  std::uint16_t port,
                                                  const std::string& port_file) {
  return {FLEET_SERVER,
          "--db",
          conninfo,
          "--listen",
          "127.0.0.1:" + std::to_string(port),
          "--cert",
          pki.path("ground.pem"),
          "--key",
          pki.path("ground.key"),
          "--aircraft-ca",
          pki.path("aircraft-ca.pem"),
          "--port-file",
          port_file};
}

// One fleet-server process; its port read from --port-file once it listens (bounded wait).
class FleetServerProcess {
 public:
  FleetServerProcess(const GatePki& pki, const std::string& conninfo, bool insecure = false,
                     std::uint16_t port = 0) {
    port_file_ = pki.path("port-" + std::to_string(counter()++));
    std::vector<std::string> argv = fleet_server_argv(pki, conninfo, port, port_file_);
    if (insecure) argv.push_back("--insecure");
    process_ = std::make_unique<test_support::ChildProcess>(argv);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline && process_->running()) {
      if (auto text = common::read_file(port_file_)) {
        port_ = static_cast<std::uint16_t>(std::stoi(*text));
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ~FleetServerProcess() { ::unlink(port_file_.c_str()); }

  bool listening() const { return port_ != 0; }
  std::uint16_t port() const { return port_; }
  std::string log() const { return process_->output(); }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::unique_ptr<test_support::ChildProcess> process_;
  std::string port_file_;
  std::uint16_t port_ = 0;
};

inline fleet::HttpsClientOptions client_options(const GatePki& pki, const std::string& who,
                                                std::uint16_t port) {
  return fleet::HttpsClientOptions{.host = "127.0.0.1",
                                   .port = port,
                                   .server_name = kGroundName,
                                   .tls = pki.client(who),
                                   .timeout = std::chrono::milliseconds(10000)};
}

// A database "fleet" on a server of the test's own, and the PKI.
class GateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto started = fleet::LocalPostgres::start();
    ASSERT_TRUE(started.ok()) << started.to_string();
    server_.emplace(std::move(*started));
    FLEET_ASSERT_OK(server_->create_database("fleet"));
    auto store = fleet::FleetStore::open(conninfo());
    ASSERT_TRUE(store.ok()) << store.to_string();
    store_.emplace(std::move(*store));
  }
  void TearDown() override {
    if (HasFailure() && server_) std::cerr << "postgres log:\n" << server_->log();
    store_.reset();
    server_.reset();
  }
  std::string conninfo() const { return server_->conninfo("fleet"); }
  fleet::FleetStore& store() { return *store_; }
  std::int64_t count(fleet::ItemKind kind) {
    auto counts = store_->item_counts();
    EXPECT_TRUE(counts.ok()) << counts.to_string();
    return counts.ok() ? counts->at(kind) : -1;
  }

  GatePki pki_;

 private:
  std::optional<fleet::LocalPostgres> server_;
  std::optional<fleet::FleetStore> store_;
};

}  // namespace fleet_test
