// A live cabin for the process tests: the real cabin-hub, seat-agents each on its own
// seat-board-sim (v1, 25 Hz) on a pty, cabin-ctl as the crew, on loopback DDS. Secured by default
// with a throwaway PKI made by cabin-pki in a temporary directory (use_insecure() for the
// comparison runs). Every wait is bounded; every child is stopped by its PID in TearDown, and
// the files and directories made are removed.
//
// A test target that includes this defines SEAT_BOARD_SIM, SEAT_AGENT, CABIN_HUB, CABIN_CTL,
// CABIN_PKI and CABIN_DDS_PROFILES as the paths of those executables and the profiles file.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "test_support/agent_socket.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace test_support {

using namespace std::chrono_literals;

using nlohmann::json;

inline constexpr std::chrono::milliseconds kStartLimit{15'000};
inline constexpr std::chrono::milliseconds kDiscoveryLimit{20'000};

// wait_until, polling every 100 ms: a check often runs cabin-ctl.
template <typename Pred>
bool poll_until(Pred pred, std::chrono::milliseconds limit) {
  return wait_until(pred, limit, std::chrono::milliseconds(100));
}

struct Seat {
  std::string id;
  std::string link, socket, status_file, config, outbox;
  ChildProcess* sim = nullptr;
  ChildProcess* agent = nullptr;
};

class LiveCabin : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }
  void TearDown() override {
    // Agents before their boards, then the hub.
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) (*it)->stop();
    children_.clear();
    for (const std::string& p : files_) {
      std::remove(p.c_str());
      std::remove((p + ".tmp").c_str());
    }
    if (!pki_dir_.empty()) std::filesystem::remove_all(pki_dir_);
    // A damaged outbox is kept aside as "<outbox>.bad-<ms>".
    for (const std::string& prefix : bad_prefixes_) {
      const std::filesystem::path p(prefix);
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(p.parent_path(), ec)) {
        if (entry.path().string().rfind(prefix, 0) == 0) std::filesystem::remove(entry.path(), ec);
      }
    }
  }

  // Before start_hub: the cabin runs without DDS Security (every process gets --insecure).
  void use_insecure() { secure_ = false; }
  bool secure() const { return secure_; }
  // The cabin's PKI (made at the first use): a directory per node, as cabin-pki makes it.
  const std::string& pki_dir() {
    if (pki_dir_.empty()) {
      pki_dir_ = test_support::unique_tmp_path("live-cabin-pki");
      const RunResult r = run_to_end({CABIN_PKI, "init", "--out", pki_dir_, "--seats", "1A-1B"},
                                     std::chrono::seconds(30));
      EXPECT_EQ(r.code, 0) << r.output;
    }
    return pki_dir_;
  }
  // The node directory of seat_id (issued now if the PKI has none yet), or of "cabin-hub".
  std::string node_dir(const std::string& node) {
    const std::string dir = pki_dir() + "/" + node;
    if (!std::filesystem::exists(dir)) {
      const RunResult r = run_to_end({CABIN_PKI, "add-node", "--pki", pki_dir(), "--node", node},
                                     std::chrono::seconds(30));
      EXPECT_EQ(r.code, 0) << r.output;
    }
    return dir;
  }
  // Before start_hub: the hub knows only these seats (--seat-map).
  void use_seat_map(const std::vector<std::string>& seats) {
    const std::string path = tmp("live-cabin-seats", ".txt");
    std::ofstream out(path);
    for (const std::string& id : seats) out << id << "\n";
    hub_extra_args_ = {"--seat-map", path};
  }
  // --security <node dir> in a secured cabin, else --insecure.
  std::vector<std::string> security_args(const std::string& node) {
    if (!secure_) return {"--insecure"};
    return {"--security", node_dir(node)};
  }

  void use_domain(int offset) { use_domain_id(proto_test::test_domain(offset)); }
  void use_domain_id(int id) {
    domain_ = id;
    db_ = tmp("agent-dds-hub", ".db");
    hub_socket_ = tmp("agent-dds-hub", ".sock");
    for (const char* suffix : {"-wal", "-shm"}) files_.push_back(db_ + suffix);
  }
  std::string tmp(const std::string& stem, const std::string& suffix = "") {
    files_.push_back(test_support::unique_tmp_path(stem) + suffix);
    return files_.back();
  }
  ChildProcess* spawn(std::vector<std::string> argv) {
    children_.push_back(std::make_unique<ChildProcess>(std::move(argv)));
    return children_.back().get();
  }

  // Starts the hub and waits until cabin-ctl reaches it (a killed hub leaves its socket file).
  void start_hub() {
    std::vector<std::string> argv{CABIN_HUB,
                                  "--db",
                                  db_,
                                  "--domain",
                                  std::to_string(domain_),
                                  "--profiles",
                                  CABIN_DDS_PROFILES,
                                  "--control-socket",
                                  hub_socket_};
    for (std::string& a : security_args("cabin-hub")) argv.push_back(std::move(a));
    argv.insert(argv.end(), hub_extra_args_.begin(), hub_extra_args_.end());
    hub_ = spawn(std::move(argv));
    ASSERT_TRUE(poll_until([&] { return ctl({"status"}).code == 0; }, kStartLimit))
        << hub_->output();
  }

  // A board simulator on a pty and a seat-agent on it with lockout.source "hub". config_patch is
  // merged into the agent's configuration (RFC 7386).
  Seat& add_seat(const std::string& id, std::vector<std::string> sim_extra = {},
                 const json& maintenance = nullptr, const json& config_patch = nullptr) {
    Seat& s = new_agent_files(id, maintenance, config_patch);
    s.link = tmp("agent-dds-pty-" + id);
    std::vector<std::string> sim_argv{SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link",
                                      s.link,         "--rate",     "25"};
    sim_argv.insert(sim_argv.end(), sim_extra.begin(), sim_extra.end());
    s.sim = spawn(sim_argv);
    EXPECT_TRUE(test_support::wait_for_path(s.link, 5s)) << s.sim->output();
    start_agent(s);
    return s;
  }
  // Another seat computer for the same seat: a new agent (its own files, nothing carried over) on
  // the boards of `board`, whose agent must be stopped first.
  Seat& replace_agent(const Seat& board, const json& maintenance, const json& config_patch) {
    Seat& s = new_agent_files(board.id, maintenance, config_patch);
    s.link = board.link;
    s.sim = board.sim;
    start_agent(s);
    return s;
  }
  Seat& new_agent_files(const std::string& id, const json& maintenance, const json& config_patch) {
    seats_.push_back(std::make_unique<Seat>());
    Seat& s = *seats_.back();
    s.id = id;
    s.socket = tmp("agent-dds-" + id, ".sock");
    s.status_file = tmp("agent-dds-" + id, ".status.json");
    s.config = tmp("agent-dds-" + id, ".json");
    s.outbox = tmp("agent-dds-" + id, ".outbox.json");
    bad_prefixes_.push_back(s.outbox + ".bad-");
    json config{{"lockout", {{"source", "hub"}}},
                {"cabin",
                 {{"dds_profile", "loopback"},
                  {"profiles_file", CABIN_DDS_PROFILES},
                  {"hub_silence_ms", 3000},
                  {"outbox", s.outbox}}}};
    if (!maintenance.is_null()) config["maintenance"] = maintenance;
    if (!config_patch.is_null()) config.merge_patch(config_patch);
    std::ofstream(s.config) << config.dump();
    return s;
  }
  // Maintenance on the simulated rig (seat-board-sim --rig-pty rig) with short timings; a new
  // calibration is saved to calibration_out.
  static json rig_maintenance(const std::string& rig, const std::string& calibration_out) {
    return {{"rig_device", rig},
            {"rig_timeout_ms", 1500},
            {"calibration_out", calibration_out},
            {"normalization", {{"settle_ms", 400}, {"measure_ms", 400}}}};
  }
  // The seat's stored calibration-set versions (cabin-ctl calibration SEAT --json).
  json calibration_versions(const std::string& seat_id) const {
    return ctl_json({"calibration", seat_id, "--db", db_});
  }
  // The hub heard the seat in auto, and the seat's own status shows an empty mat and a normal
  // supervisor: a procedure can start.
  void wait_ready_for_maintenance(const Seat& seat) {
    json s;
    ASSERT_TRUE(poll_until(
        [&] {
          s = hub_status();
          const json* one = seat_in(s, seat.id);
          return one != nullptr && one->value("heard", false) && one->value("mode", "") == "auto";
        },
        kDiscoveryLimit))
        << s.dump(2) << agent_logs();
    ASSERT_TRUE(poll_until(
        [&] {
          const json a = agent_test::status_of(seat.socket);
          return a.contains("metrics") && a["metrics"]["has_contact"] == false &&
                 a["safety"]["state"] == "normal";
        },
        10s))
        << agent_logs();
  }
  // Waits (bounded) until the seat's outbox holds no record and no calibration set.
  bool outbox_empty(const Seat& seat, std::chrono::milliseconds limit) {
    return poll_until(
        [&] {
          const json box = json::parse(read_file(seat.outbox), nullptr, false);
          return box.is_object() && box["records"].empty() && box["calibration_sets"].empty();
        },
        limit);
  }
  void start_agent(Seat& s) {
    std::vector<std::string> argv{SEAT_AGENT,
                                  "--seat-id",
                                  s.id,
                                  "--device",
                                  s.link,
                                  "--protocol",
                                  "v1",
                                  "--config",
                                  s.config,
                                  "--control-socket",
                                  s.socket,
                                  "--status-file",
                                  s.status_file,
                                  "--domain",
                                  std::to_string(domain_)};
    for (std::string& a : security_args("seat-" + s.id)) argv.push_back(std::move(a));
    s.agent = spawn(std::move(argv));
    EXPECT_TRUE(test_support::wait_for_path(s.socket, kStartLimit)) << s.agent->output();
  }

  using Run = test_support::RunResult;
  Run ctl(std::vector<std::string> args) const {
    std::vector<std::string> argv = {CABIN_CTL, "--control-socket", hub_socket_};
    argv.insert(argv.end(), args.begin(), args.end());
    return test_support::run_to_end(std::move(argv), 15s);
  }
  json ctl_json(std::vector<std::string> args) const {
    args.push_back("--json");
    const Run r = ctl(std::move(args));
    if (r.code != 0) return json();
    return json::parse(r.output, nullptr, false);
  }
  json hub_status() const { return ctl_json({"status"}); }

  // Waits (bounded) until the hub's ack has emptied the seat's outbox, then checks, 2 s later,
  // that record_id is stored exactly once. Returns the seat's history.
  json expect_delivered_once(const Seat& seat, const std::string& seat_id,
                             const std::string& record_id) {
    json box;
    EXPECT_TRUE(poll_until(
        [&] {
          box = json::parse(read_file(seat.outbox), nullptr, false);
          return box.is_object() && box["records"].empty();
        },
        10s))
        << read_file(seat.outbox) << agent_logs();
    std::this_thread::sleep_for(2000ms);
    const json history = ctl_json({"history", seat_id, "--db", db_});
    EXPECT_TRUE(history.is_array()) << history.dump();
    std::size_t ours = 0;
    for (const json& r : history) ours += r["record_id"] == record_id ? 1 : 0;
    EXPECT_EQ(ours, 1U) << history.dump(2);
    return history;
  }

  static const json* seat_in(const json& status, const std::string& id) {
    if (!status.is_object() || !status.contains("seats")) return nullptr;
    for (const json& s : status["seats"]) {
      if (s.value("seat", "") == id) return &s;
    }
    return nullptr;
  }
  // Every seat heard and acknowledging seq with the given mode.
  bool all_seats(const json& status, std::uint32_t seq, const std::string& mode) const {
    for (const auto& seat : seats_) {
      const json* s = seat_in(status, seat->id);
      if (s == nullptr || !s->value("heard", false)) return false;
      if (s->value("acked_lockout_seq", -1) != static_cast<int>(seq)) return false;
      if (s->value("mode", "") != mode) return false;
    }
    return true;
  }
  std::string agent_logs() const {
    std::string out;
    for (const auto& s : seats_) out += "--- " + s->id + "\n" + s->agent->output();
    return out;
  }

  bool secure_ = true;
  std::string pki_dir_;
  std::vector<std::string> hub_extra_args_;
  int domain_ = 0;
  std::string db_, hub_socket_;
  ChildProcess* hub_ = nullptr;
  std::vector<std::unique_ptr<Seat>> seats_;
  std::vector<std::unique_ptr<ChildProcess>> children_;
  std::vector<std::string> files_;
  std::vector<std::string> bad_prefixes_;
};

}  // namespace test_support
