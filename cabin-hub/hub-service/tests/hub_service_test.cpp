// The hub's application layer as plain calls: seat statuses, records, crew requests and ticks
// in simulated time, on a real SQLite file in /tmp (removed after each test). No DDS.
#include "hub_service/hub_service.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "hub_core/isa.hpp"
#include "proto/samples.hpp"
#include "proto/validate.hpp"
#include "storage/cabin_store.hpp"
#include "test_support/child_process.hpp"

namespace {

using cabin_hub::Hub;
using cabin_hub::HubConfig;
using cabin_hub::HubOutput;
using cabin_hub::RequestError;
using cabin_hub::TimeMs;
using nlohmann::json;

constexpr TimeMs kT0 = 1'772'323'200'000;  // 2026-03-01T00:00:00Z
constexpr double kCruiseKpa = 77.9;        // ~7,000 ft cabin

class HubTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = test_support::unique_tmp_path("hub-service-test") + ".db";
    storage::StoreOptions options;
    options.database.busy_timeout_ms = 20;  // a held lock shows up at once
    options.now_ms = [this] { return clock_ms_; };
    auto store = storage::CabinStore::open(path_, options);
    ASSERT_TRUE(store.ok()) << store.to_string();
    store_.emplace(std::move(*store));
  }
  void TearDown() override {
    write_lock_.reset();
    other_db_.reset();
    hub_.reset();
    store_.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path_ + suffix).c_str());
  }

  Hub& start(HubConfig config = {}, const cabin_hub::FlightRestore& restore = {}) {
    hub_.reset();
    hub_ = std::make_unique<Hub>(
        config, *store_, kT0, [this](const cabin_hub::LogEvent& e) { events_.push_back(e.event); });
    first_ = hub_->start(kT0, restore);
    return *hub_;
  }

  static cabin::SeatStatus status(const std::string& id, std::uint32_t acked_seq,
                                  std::optional<double> kpa = std::nullopt) {
    cabin::SeatStatus s = proto::make_seat_status(id, kT0);
    s.acked_lockout_seq(acked_seq);
    s.mode(cabin::MODE_AUTO);
    if (kpa) {
      s.seat_cabin_pressure_valid(true);
      s.seat_cabin_pressure_kpa(static_cast<float>(*kpa));
    }
    return s;
  }

  static cabin::MaintenanceRecord record(const std::string& seat, const std::string& id) {
    cabin::MaintenanceRecord r;
    r.seat_id(seat);
    r.record_id(id);
    r.kind(cabin::MAINT_RECALIBRATE);
    r.started_ms(kT0 - 60'000);
    r.finished_ms(kT0 - 30'000);
    r.duration_ms(30'000);
    r.passed(true);
    r.summary("recalibrated 72 FSRs");
    r.details_json(R"({"sensors": 72})");
    return r;
  }

  json seat_json(TimeMs now, const std::string& id) {
    const json status = hub_->status(now);
    for (const json& s : status["seats"]) {
      if (s["seat"] == id) return s;
    }
    return json();
  }

  std::size_t history_count(const std::string& seat, storage::MaintenanceKind kind) {
    storage::HistoryFilter f;
    f.seat_id = seat;
    f.kind = kind;
    auto h = store_->history(f);
    EXPECT_TRUE(h.ok()) << h.to_string();
    return h.ok() ? h->size() : 0;
  }

  bool logged(const std::string& event) const {
    return std::find(events_.begin(), events_.end(), event) != events_.end();
  }

  // Another writer takes the database's write lock and holds it until release_write_lock().
  void hold_write_lock() {
    auto other = storage::Database::open(path_);
    ASSERT_TRUE(other.ok());
    other_db_.emplace(std::move(*other));
    auto txn = storage::Transaction::begin(*other_db_);
    ASSERT_TRUE(txn.ok());
    write_lock_.emplace(std::move(*txn));
  }
  void release_write_lock() {
    ASSERT_TRUE(write_lock_.has_value());
    ASSERT_TRUE(write_lock_->commit().ok());
    write_lock_.reset();
  }

  // The hub's own connection may not grow the file (SQLite's page limit): every write that
  // needs a new page fails with SQLITE_FULL, as on a full disk, until room_again().
  void no_room_left() {
    ASSERT_TRUE(store_->database().exec_script("PRAGMA max_page_count = 1", "fill").ok());
  }
  void room_again() {
    ASSERT_TRUE(store_->database().exec_script("PRAGMA max_page_count = 1000000", "unfill").ok());
  }
  // A record too large for the free space of any page: it needs new ones.
  static cabin::MaintenanceRecord big_record(const std::string& seat, const std::string& id) {
    cabin::MaintenanceRecord r = record(seat, id);
    r.details_json("{\"trace\": \"" + std::string(6000, 'x') + "\"}");
    return r;
  }
  static bool carries_alarm(const HubOutput& out, std::uint32_t bit) {
    return std::any_of(out.states.begin(), out.states.end(),
                       [bit](const cabin::CabinState& s) { return (s.hub_alarms() & bit) != 0; });
  }

  std::string path_;
  TimeMs clock_ms_ = kT0;
  std::optional<storage::CabinStore> store_;
  std::unique_ptr<Hub> hub_;
  HubOutput first_;
  std::vector<std::string> events_;
  std::optional<storage::Database> other_db_;
  std::optional<storage::Transaction> write_lock_;  // declared after other_db_: ends first
};

TEST_F(HubTest, StartBroadcastsBoardingWithANewLockoutSeq) {
  start();
  ASSERT_EQ(first_.states.size(), 1U);
  EXPECT_EQ(first_.states[0].phase(), cabin::PHASE_BOARDING);
  EXPECT_FALSE(first_.states[0].lockout_active());
  EXPECT_EQ(first_.states[0].lockout_seq(), 1U);
  EXPECT_EQ(proto::validate(first_.states[0]), "");
}

TEST_F(HubTest, AStatusRegistersTheSeatAndShowsItCompliant) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", hub.lockout().seq), kT0 + 100);
  const json seat = seat_json(kT0 + 200, "12C");
  EXPECT_EQ(seat["heard"], true);
  EXPECT_EQ(seat["compliant"], true);
  EXPECT_EQ(seat["mode"], "auto");
  EXPECT_TRUE(store_->seat("12C").ok()) << "registered in the seats table";
}

TEST_F(HubTest, LockoutOnBumpsTheSeqAndListsPendingSeatsWithHowLong) {
  Hub& hub = start();
  for (const char* id : {"12A", "12B", "12C"}) (void)hub.on_seat_status(status(id, 1), kT0 + 100);

  cabin_hub::Reply r = hub.request_lockout(true, "turbulence", "crew:FA2", kT0 + 1000);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.output.states.size(), 1U) << "a lockout change is published at once";
  const cabin::CabinState& s = r.output.states[0];
  EXPECT_EQ(s.lockout_seq(), 2U);
  EXPECT_TRUE(s.lockout_active());
  EXPECT_EQ(s.lockout_reason(), cabin::LOCKOUT_TURBULENCE);
  EXPECT_EQ(s.seats_pending(), 3U);
  EXPECT_GT(s.sample_seq(), first_.states[0].sample_seq());

  // 12A and 12B obey at +2.5 s; 12C still reports the old seq.
  (void)hub.on_seat_status(status("12A", 2), kT0 + 3500);
  (void)hub.on_seat_status(status("12B", 2), kT0 + 3500);
  (void)hub.on_seat_status(status("12C", 1), kT0 + 3500);
  json st = hub.status(kT0 + 3500);
  EXPECT_EQ(st["lockout"]["compliant"], 2);
  EXPECT_EQ(st["lockout"]["all_compliant"], false);
  const json c = seat_json(kT0 + 3500, "12C");
  EXPECT_EQ(c["compliant"], false);
  EXPECT_EQ(c["pending_ms"], 2500) << "pending since the order at +1.0 s";
  EXPECT_EQ(seat_json(kT0 + 3500, "12A")["ack_latency_ms"], 2500);

  (void)hub.on_seat_status(status("12C", 2), kT0 + 4000);
  st = hub.status(kT0 + 4000);
  EXPECT_EQ(st["lockout"]["all_compliant"], true);
  EXPECT_TRUE(logged("lockout_complied"));

  storage::AuditFilter acks;
  acks.kind = "ack";
  auto trail = store_->audit(acks);
  ASSERT_TRUE(trail.ok());
  std::size_t for_seq2 = 0;
  for (const auto& e : *trail) for_seq2 += json::parse(e.detail)["lockout_seq"] == 2 ? 1 : 0;
  EXPECT_EQ(for_seq2, 3U) << "one acknowledgement per seat in the audit trail";
}

TEST_F(HubTest, AcknowledgementsDoNotRepublishTheCabinStateEachButTheCountsFollowSoon) {
  Hub& hub = start();
  const std::vector<std::string> seats = {"12A", "12B", "12C", "12D"};
  for (const auto& id : seats) (void)hub.on_seat_status(status(id, 1), kT0 + 100);
  (void)hub.tick(kT0 + 1000);
  ASSERT_TRUE(hub.request_lockout(true, "turbulence", "crew", kT0 + 2000).ok());
  cabin_hub::Reply off = hub.request_lockout(false, "", "crew", kT0 + 3000);
  ASSERT_EQ(off.output.states.size(), 1U) << "the release itself goes out at once";
  EXPECT_EQ(off.output.states[0].seats_pending(), 4U);
  // Every seat acknowledges within 20 ms: no CabinState for that.
  std::size_t states = 0;
  for (std::size_t i = 0; i < seats.size(); ++i) {
    states += hub.on_seat_status(status(seats[i], 3), kT0 + 3005 + 5 * static_cast<TimeMs>(i))
                  .states.size();
  }
  EXPECT_EQ(states, 0U);
  // The next status after the counts period carries the new count.
  const HubOutput later = hub.on_seat_status(status("12A", 3), kT0 + 3300);
  ASSERT_EQ(later.states.size(), 1U);
  EXPECT_EQ(later.states[0].seats_pending(), 0U);
  EXPECT_EQ(later.states[0].lockout_seq(), off.output.states[0].lockout_seq());
}

TEST_F(HubTest, WriteBehindPublishesFirstAndWritesWhenAsked) {
  HubConfig config;
  config.write_behind = true;
  Hub& hub = start(config);
  (void)hub.on_seat_status(status("12A", 1), kT0 + 100);
  (void)hub.write_queued(kT0 + 100);
  storage::AuditFilter acks;
  acks.kind = "ack";
  const std::size_t before = store_->audit(acks)->size();  // the boarding state's
  cabin_hub::Reply r = hub.request_lockout(true, "turbulence", "crew", kT0 + 1000);
  ASSERT_EQ(r.output.states.size(), 1U) << "published at once";
  (void)hub.on_seat_status(status("12A", 2), kT0 + 1010);
  EXPECT_EQ(store_->audit(acks)->size(), before) << "not written yet";
  EXPECT_EQ(seat_json(kT0 + 1010, "12A")["ack_latency_ms"], 10) << "stamped on arrival";
  (void)hub.write_queued(kT0 + 1020);
  EXPECT_EQ(store_->audit(acks)->size(), before + 1);
  // A record is acknowledged to the seat only once it is stored.
  EXPECT_TRUE(hub.on_maintenance_record(record("12A", "12A-1-1"), kT0 + 1100).acks.empty());
  const HubOutput written = hub.write_queued(kT0 + 1110);
  ASSERT_EQ(written.acks.size(), 1U);
  EXPECT_TRUE(written.acks[0].stored());
  EXPECT_EQ(history_count("12A", storage::MaintenanceKind::kRecalibrate), 1U);
}

TEST_F(HubTest, ASeatThatStopsReportingIsSilentAndNotCompliant) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("14A", 1), kT0);
  const HubOutput out = hub.tick(kT0 + 4000);  // silence timeout 3 s
  const json seat = seat_json(kT0 + 4000, "14A");
  EXPECT_EQ(seat["silent"], true);
  EXPECT_EQ(seat["compliant"], false);
  EXPECT_TRUE(logged("seat_silent"));
  ASSERT_EQ(out.states.size(), 1U);
  EXPECT_EQ(out.states[0].seats_reporting(), 0U);
  EXPECT_EQ(out.states[0].seats_pending(), 1U);
}

TEST_F(HubTest, DepressurizationByLevelIsBroadcastAndOrdersAnEmergencyLockout) {
  Hub& hub = start();
  const double kpa = 68.0;  // ~10,600 ft: above the 10,000 ft limit
  std::optional<cabin::CabinState> latched;
  for (TimeMs t = kT0 + 1000; t <= kT0 + 8000 && !latched; t += 1000) {
    for (const char* id : {"3A", "3B", "3C"}) (void)hub.on_seat_status(status(id, 1, kpa), t);
    for (const auto& s : hub.tick(t).states) {
      if (s.depressurized()) latched = s;
    }
  }
  ASSERT_TRUE(latched) << "no CabinState with depressurized";
  EXPECT_TRUE(latched->cabin_pressure_valid());
  EXPECT_NEAR(latched->cabin_pressure_kpa(), kpa, 0.01);
  EXPECT_GT(latched->cabin_altitude_ft(), 10'000.0F);
  EXPECT_TRUE(latched->lockout_active());
  EXPECT_EQ(latched->lockout_reason(), cabin::LOCKOUT_EMERGENCY);
  EXPECT_EQ(hub.depressurization().cause, cabin_hub::DepressurizationCause::kLevel);
  EXPECT_EQ(hub.reset_depressurization("crew", kT0 + 9000).error, RequestError::kRefused)
      << "still above the limit";
}

TEST_F(HubTest, DepressurizationByRateLatchesBeforeTheLevel) {
  HubConfig config;
  config.depressurization_lockout = false;
  Hub& hub = start(config);
  // 0.3 kPa/s from 80 kPa: ~6,000 ft/min of cabin climb; 69.7 kPa is 34 s away.
  bool latched = false;
  TimeMs t = kT0;
  for (int i = 0; i < 30 && !latched; ++i) {
    t += 1000;
    const double kpa = 80.0 - 0.3 * i;
    for (const char* id : {"3A", "3B", "3C"}) (void)hub.on_seat_status(status(id, 1, kpa), t);
    for (const auto& s : hub.tick(t).states) latched = latched || s.depressurized();
  }
  ASSERT_TRUE(latched);
  EXPECT_EQ(hub.depressurization().cause, cabin_hub::DepressurizationCause::kRate);
  EXPECT_LT(hub.pressure().altitude_ft, 10'000.0);
  EXPECT_GT(hub.depressurization().climb_rate_fpm, 2000.0);
  EXPECT_FALSE(hub.lockout().active) << "lockout on depressurization is off in this config";
}

TEST_F(HubTest, ADriftingSeatSensorGivesOneFindingStoredOnce) {
  Hub& hub = start();
  for (TimeMs t = kT0 + 1000; t <= kT0 + 120'000; t += 1000) {
    for (const char* id : {"5A", "5B", "5C"})
      (void)hub.on_seat_status(status(id, 1, kCruiseKpa), t);
    (void)hub.on_seat_status(status("5D", 1, kCruiseKpa + 2.1), t);  // 2.1 kPa high, for 2 min
    (void)hub.tick(t);
  }
  EXPECT_EQ(history_count("5D", storage::MaintenanceKind::kFinding), 1U);
  EXPECT_EQ(history_count("5A", storage::MaintenanceKind::kFinding), 0U);
  EXPECT_EQ(seat_json(kT0 + 120'000, "5D")["drifting"], true);
  EXPECT_NEAR(hub.pressure().pressure_kpa, kCruiseKpa, 0.01) << "the drifting seat is left out";
}

TEST_F(HubTest, AssignmentSendsTheStoredProfile) {
  ASSERT_TRUE(store_
                  ->put_profile({"p-7f3a", storage::IdealModel::kMergl, 0.4,
                                 R"({"air_spring_kpa":[2.5,1.0],"flights":3})", kT0 - 1000})
                  .ok());
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  cabin_hub::Reply r =
      hub.assign_passenger("12C", "p-7f3a", std::nullopt, std::nullopt, "crew", kT0 + 100);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.output.commands.size(), 1U);
  const cabin::SeatCommand& c = r.output.commands[0];
  EXPECT_EQ(c.seat_id().to_string(), "12C");
  EXPECT_EQ(c.kind(), cabin::CMD_ASSIGN_PASSENGER);
  EXPECT_EQ(c.profile().passenger_id().to_string(), "p-7f3a");
  EXPECT_EQ(c.profile().ideal_model(), cabin::IDEAL_MERGL);
  EXPECT_FLOAT_EQ(c.profile().lumbar_preference(), 0.4F);
  EXPECT_TRUE(c.profile().has_learned());
  EXPECT_FLOAT_EQ(c.profile().learned_air_spring_kpa()[0], 2.5F);
  EXPECT_EQ(c.profile().flights_learned(), 3U);
  EXPECT_EQ(proto::validate(c), "");
  EXPECT_EQ(r.result["new_profile"], false);
}

TEST_F(HubTest, ARestartedSeatThatForgotItsPassengerGetsTheProfileAgainOnce) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  ASSERT_TRUE(hub.assign_passenger("12C", "p-9", std::nullopt, std::nullopt, "crew", kT0).ok());
  // Before the seat could apply it: no re-send.
  EXPECT_TRUE(hub.on_seat_status(status("12C", 1), kT0 + 1000).commands.empty());
  cabin::SeatStatus with = status("12C", 1);
  with.passenger_id("p-9");
  EXPECT_TRUE(hub.on_seat_status(with, kT0 + 2000).commands.empty());
  // The agent restarted: it reports nobody. The profile goes out again, then not again at once.
  const HubOutput out = hub.on_seat_status(status("12C", 1), kT0 + 60'000);
  ASSERT_EQ(out.commands.size(), 1U);
  EXPECT_EQ(out.commands[0].kind(), cabin::CMD_ASSIGN_PASSENGER);
  EXPECT_EQ(out.commands[0].profile().passenger_id().to_string(), "p-9");
  EXPECT_TRUE(hub.on_seat_status(status("12C", 1), kT0 + 60'500).commands.empty());
  EXPECT_TRUE(logged("profile_resent"));
}

TEST_F(HubTest, DeboardingMergesTheLearnedSettingsIntoTheProfile) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  ASSERT_TRUE(hub.assign_passenger("12C", "p-1", std::string("zenk"), 0.0, "crew", kT0).ok());
  cabin::SeatStatus s = status("12C", 1);
  s.passenger_id("p-1");
  s.learned_air_spring_kpa({2.0F, 1.5F});
  s.auto_mode_s(1800);  // 30 min in auto: the flight counts (>= 300 s)
  (void)hub.on_seat_status(s, kT0 + 1000);

  cabin_hub::Reply r = hub.request_phase("deboarding", "crew", kT0 + 2000);  // cancelled at gate
  ASSERT_TRUE(r.ok()) << r.message;
  auto stored = store_->profile("p-1");
  ASSERT_TRUE(stored.ok()) << stored.to_string();
  const json learned = json::parse(stored->learned_settings_json);
  EXPECT_DOUBLE_EQ(learned["air_spring_kpa"][0].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(learned["air_spring_kpa"][1].get<double>(), 1.5);
  EXPECT_EQ(learned["flights"], 1);
  ASSERT_EQ(r.output.commands.size(), 1U);
  EXPECT_EQ(r.output.commands[0].kind(), cabin::CMD_CLEAR_PASSENGER);

  // The next flight starts warm: the same passenger gets the learned values.
  ASSERT_TRUE(hub.request_phase("boarding", "crew", kT0 + 3000).ok());
  cabin_hub::Reply again =
      hub.assign_passenger("12C", "p-1", std::nullopt, std::nullopt, "crew", kT0 + 4000);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again.output.commands.size(), 1U);
  EXPECT_TRUE(again.output.commands[0].profile().has_learned());
  EXPECT_FLOAT_EQ(again.output.commands[0].profile().learned_air_spring_kpa()[1], 1.5F);
}

// The ground merges flights, not the hub's running average: each deboarding's audit row carries
// that flight's own values (gate-sync sends them up as the passenger's contribution).
TEST_F(HubTest, EachDeboardingAuditsTheFlightsOwnValuesBesideTheMergedOnes) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  ASSERT_TRUE(store_
                  ->put_profile({"p-1", storage::IdealModel::kZenk, 0.0,
                                 R"({"air_spring_kpa":[2.0,1.0],"flights":2})", kT0 - 1000})
                  .ok());
  ASSERT_TRUE(hub.assign_passenger("12C", "p-1", std::nullopt, std::nullopt, "crew", kT0).ok());
  cabin::SeatStatus s = status("12C", 1);
  s.passenger_id("p-1");
  s.learned_air_spring_kpa({3.0F, 2.5F});
  s.auto_mode_s(1800);
  (void)hub.on_seat_status(s, kT0 + 1000);
  ASSERT_TRUE(hub.request_phase("deboarding", "crew", kT0 + 2000).ok());

  auto rows = store_->audit({.kind = std::string(storage::audit_kind::kDeboard)});
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 1U);
  const json detail = json::parse(rows->front().detail);
  EXPECT_EQ(detail["merged"], true);
  EXPECT_EQ(detail["flight"]["air_spring_kpa"], json({3.0, 2.5}));
  EXPECT_EQ(detail["flight"]["auto_mode_s"], 1800);
  EXPECT_NEAR(detail["learned_air_spring_kpa"][0].get<double>(), 2.3, 1e-9);  // 0.7 * 2 + 0.3 * 3
  EXPECT_EQ(detail["flights_learned"], 3);
}

TEST_F(HubTest, AnErasureDeletesTheProfileAuditsItAndNothingOfTheFlightIsLearnedAgain) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  ASSERT_TRUE(hub.assign_passenger("12C", "p-1", std::string("zenk"), 0.0, "crew", kT0).ok());
  cabin::SeatStatus s = status("12C", 1);
  s.passenger_id("p-1");
  s.learned_air_spring_kpa({2.0F, 1.5F});
  s.auto_mode_s(1800);
  (void)hub.on_seat_status(s, kT0 + 1000);
  ASSERT_TRUE(store_->profile("p-1").ok());

  cabin_hub::Reply erased = hub.handle_request(
      json{{"cmd", "erase"}, {"actor", "gate-sync"}, {"passenger", "p-1"}}, kT0 + 1500);
  ASSERT_TRUE(erased.ok()) << erased.message;
  EXPECT_EQ(erased.result["had_profile"], true);
  EXPECT_EQ(erased.result["seats"], json::array({"12C"}));
  EXPECT_EQ(store_->profile("p-1").code(), storage::ErrorCode::kNotFound);
  auto audited = store_->audit({.kind = std::string(storage::audit_kind::kErasure)});
  ASSERT_TRUE(audited.ok());
  ASSERT_EQ(audited->size(), 1U);
  EXPECT_EQ(audited->front().actor, "gate-sync");

  // The seat still reports the passenger: deboarding keeps nothing of them.
  ASSERT_TRUE(hub.request_phase("deboarding", "crew", kT0 + 2000).ok());
  EXPECT_EQ(store_->profile("p-1").code(), storage::ErrorCode::kNotFound);
  // Asked again (a confirmation lost on the way up): harmless, and says there was none.
  cabin_hub::Reply again = hub.handle_request(
      json{{"cmd", "erase"}, {"actor", "gate-sync"}, {"passenger", "p-1"}}, kT0 + 3000);
  ASSERT_TRUE(again.ok()) << again.message;
  EXPECT_EQ(again.result["had_profile"], false);
  const cabin_hub::Reply bad =
      hub.handle_request(json{{"cmd", "erase"}, {"passenger", "p 1"}}, kT0 + 3000);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message.find("passenger id"), std::string::npos) << bad.message;
}

TEST_F(HubTest, AManifestIsAuditedAndTheGroundsProfilesMakeTheNextAssignmentWarm) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  cabin_hub::Reply manifest =
      hub.handle_request(json{{"cmd", "manifest"}, {"passengers", {"p-1", "p-2"}}}, kT0 + 100);
  ASSERT_TRUE(manifest.ok()) << manifest.message;
  EXPECT_EQ(manifest.result["passengers"], 2);
  auto audited = store_->audit({.kind = std::string(storage::audit_kind::kManifest)});
  ASSERT_TRUE(audited.ok());
  ASSERT_EQ(audited->size(), 1U);
  EXPECT_EQ(json::parse(audited->front().detail)["passengers"], json({"p-1", "p-2"}));

  const json ground = {{{"passenger_id", "p-1"},
                        {"flights", 3},
                        {"time_in_auto_ms", 9000000},
                        {"has_learned", true},
                        {"air_spring_kpa", {3.25, 2.5}},
                        {"last_recorded_ms", kT0 - 1000},
                        {"last_seat_id", "4A"}}};
  cabin_hub::Reply loaded =
      hub.handle_request(json{{"cmd", "load_profiles"}, {"profiles", ground}}, kT0 + 200);
  ASSERT_TRUE(loaded.ok()) << loaded.message;
  EXPECT_EQ(loaded.result["loaded"], json({"p-1"}));
  cabin_hub::Reply r =
      hub.assign_passenger("12C", "p-1", std::nullopt, std::nullopt, "crew", kT0 + 300);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.output.commands.size(), 1U);
  EXPECT_TRUE(r.output.commands[0].profile().has_learned());
  EXPECT_FLOAT_EQ(r.output.commands[0].profile().learned_air_spring_kpa()[0], 3.25F);
  EXPECT_EQ(r.output.commands[0].profile().flights_learned(), 3U);

  cabin_hub::Reply bad =
      hub.handle_request(json{{"cmd", "manifest"}, {"passengers", {"p-1", "p 2"}}}, kT0 + 400);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message.find("passengers[1]"), std::string::npos) << bad.message;
  cabin_hub::Reply no_field = hub.handle_request(
      json{{"cmd", "load_profiles"}, {"profiles", {{{"passenger_id", "p-3"}}}}}, kT0 + 400);
  EXPECT_FALSE(no_field.ok());
  EXPECT_NE(no_field.message.find("profiles[0]"), std::string::npos) << no_field.message;
}

TEST_F(HubTest, AMaintenanceRecordIsStoredOnceAndAckedEvenWhenResent) {
  Hub& hub = start();
  for (int i = 0; i < 3; ++i) {
    const HubOutput out = hub.on_maintenance_record(record("7B", "7B-1-1"), kT0 + 100 * i);
    ASSERT_EQ(out.acks.size(), 1U) << "send " << i;
    EXPECT_TRUE(out.acks[0].stored());
    EXPECT_EQ(out.acks[0].record_id().to_string(), "7B-1-1");
  }
  EXPECT_EQ(history_count("7B", storage::MaintenanceKind::kRecalibrate), 1U);
  EXPECT_EQ(hub.counters().records_stored, 1U);
  EXPECT_EQ(hub.counters().records_duplicate, 2U);
  EXPECT_TRUE(store_->seat("7B").ok()) << "a record registers its seat";
}

TEST_F(HubTest, TheSameRecordIdWithOtherContentIsRefusedAndTheStoredOneKept) {
  Hub& hub = start();
  (void)hub.on_maintenance_record(record("7B", "7B-1-1"), kT0);
  cabin::MaintenanceRecord changed = record("7B", "7B-1-1");
  changed.passed(false);
  const HubOutput out = hub.on_maintenance_record(changed, kT0 + 100);
  ASSERT_EQ(out.acks.size(), 1U);
  EXPECT_FALSE(out.acks[0].stored()) << "the seat drops it: resending cannot help";
  auto kept = store_->maintenance_record("7B-1-1");
  ASSERT_TRUE(kept.ok());
  EXPECT_TRUE(kept->passed);
}

TEST_F(HubTest, ABusyDatabaseKeepsTheRecordUntilItIsStored) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("7B", 1), kT0);
  (void)hub.tick(kT0);
  ASSERT_NO_FATAL_FAILURE(hold_write_lock());  // another writer holds the lock
  HubOutput out = hub.on_maintenance_record(record("7B", "7B-9-9"), kT0 + 100);
  EXPECT_TRUE(out.acks.empty()) << "not stored, so not acknowledged";
  EXPECT_GT(hub.pending_writes(), 0U);
  EXPECT_GT(hub.counters().write_retries, 0U);
  ASSERT_NO_FATAL_FAILURE(release_write_lock());
  out = hub.tick(kT0 + 10'000);  // past any back-off
  ASSERT_EQ(out.acks.size(), 1U);
  EXPECT_TRUE(out.acks[0].stored());
  EXPECT_EQ(hub.pending_writes(), 0U);
  EXPECT_EQ(history_count("7B", storage::MaintenanceKind::kRecalibrate), 1U);
}

TEST_F(HubTest, AFullDiskKeepsTheRecordRaisesTheAlarmAndStoresItOnceThereIsRoom) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("7B", 1), kT0);
  (void)hub.tick(kT0);
  ASSERT_NO_FATAL_FAILURE(no_room_left());
  HubOutput out = hub.on_maintenance_record(big_record("7B", "7B-9-9"), kT0 + 100);
  EXPECT_TRUE(out.acks.empty()) << "a full disk is not the record's fault: no refusal";
  EXPECT_EQ(hub.counters().records_refused, 0U);
  EXPECT_NE(hub.alarm_bits() & cabin::HUB_ALARM_STORAGE, 0U) << "a full disk alarms at once";
  EXPECT_TRUE(logged("alarm_raised"));
  const json status = hub.status(kT0 + 200);
  ASSERT_EQ(status["alarms"].size(), 1U) << status.dump();
  EXPECT_EQ(status["alarms"][0]["alarm"], "storage");
  EXPECT_NE(status["alarms"][0]["cause"].get<std::string>().find("io:"), std::string::npos)
      << status.dump();
  EXPECT_TRUE(carries_alarm(hub.tick(kT0 + 1'500), cabin::HUB_ALARM_STORAGE))
      << "the crew's displays hear it in the CabinState";
  const std::size_t queued = hub.pending_writes();
  out = hub.on_maintenance_record(big_record("7B", "7B-9-9"), kT0 + 2'000);  // the seat resends
  EXPECT_TRUE(out.acks.empty());
  EXPECT_EQ(hub.pending_writes(), queued) << "a resend of a queued record is not queued twice";

  ASSERT_NO_FATAL_FAILURE(room_again());
  out = hub.tick(kT0 + 20'000);  // past any back-off
  ASSERT_EQ(out.acks.size(), 1U);
  EXPECT_TRUE(out.acks[0].stored());
  EXPECT_EQ(hub.pending_writes(), 0U);
  EXPECT_EQ(hub.alarm_bits(), 0U);
  EXPECT_TRUE(logged("alarm_cleared"));
  EXPECT_EQ(history_count("7B", storage::MaintenanceKind::kRecalibrate), 1U);
  EXPECT_FALSE(carries_alarm(hub.tick(kT0 + 22'000), cabin::HUB_ALARM_STORAGE));
}

TEST_F(HubTest, ABusyDatabaseRaisesTheStorageAlarmOnlyOnceItLasts) {
  HubConfig config;
  config.storage_alarm_after_ms = 5'000;
  Hub& hub = start(config);
  (void)hub.on_seat_status(status("7B", 1), kT0);
  (void)hub.tick(kT0);
  ASSERT_NO_FATAL_FAILURE(hold_write_lock());
  (void)hub.on_maintenance_record(record("7B", "7B-9-9"), kT0 + 100);
  (void)hub.tick(kT0 + 2'000);
  EXPECT_EQ(hub.alarm_bits(), 0U) << "a lock held for a moment is no alarm";
  for (TimeMs t = kT0 + 3'000; t <= kT0 + 12'000; t += 1'000) (void)hub.tick(t);
  EXPECT_NE(hub.alarm_bits() & cabin::HUB_ALARM_STORAGE, 0U);
  ASSERT_NO_FATAL_FAILURE(release_write_lock());
  const HubOutput out = hub.tick(kT0 + 30'000);
  ASSERT_EQ(out.acks.size(), 1U);
  EXPECT_EQ(hub.alarm_bits(), 0U);
}

TEST_F(HubTest, AFullWriteQueueLeavesRecordsWithTheSeatsUntilThereIsRoom) {
  HubConfig config;
  config.max_queued_writes = 100;
  Hub& hub = start(config);
  (void)hub.on_seat_status(status("7B", 1), kT0);
  (void)hub.tick(kT0);
  ASSERT_NO_FATAL_FAILURE(hold_write_lock());
  constexpr int kRecords = 150;
  auto id = [](int i) { return "7B-1-" + std::to_string(i); };
  for (int i = 0; i < kRecords; ++i) {
    EXPECT_TRUE(hub.on_maintenance_record(record("7B", id(i)), kT0 + 100 + i).acks.empty());
  }
  EXPECT_LE(hub.pending_writes(), 100U);
  EXPECT_GT(hub.counters().records_deferred, 0U);
  EXPECT_NE(hub.alarm_bits() & cabin::HUB_ALARM_WRITE_QUEUE, 0U);
  ASSERT_NO_FATAL_FAILURE(release_write_lock());

  // The seats send what was not acknowledged again; the hub takes it once there is room.
  std::set<std::string> stored;
  for (int round = 0; round < 10 && stored.size() < kRecords; ++round) {
    const TimeMs t = kT0 + 60'000 * (round + 1);
    for (const auto& ack : hub.tick(t).acks) stored.insert(ack.record_id().to_string());
    for (int i = 0; i < kRecords; ++i) {
      if (stored.count(id(i)) > 0) continue;
      for (const auto& ack : hub.on_maintenance_record(record("7B", id(i)), t + 1).acks) {
        stored.insert(ack.record_id().to_string());
      }
    }
  }
  EXPECT_EQ(stored.size(), static_cast<std::size_t>(kRecords));
  EXPECT_EQ(history_count("7B", storage::MaintenanceKind::kRecalibrate),
            static_cast<std::size_t>(kRecords));
  EXPECT_EQ(hub.counters().records_refused, 0U);
  EXPECT_EQ(hub.alarm_bits() & cabin::HUB_ALARM_WRITE_QUEUE, 0U);
}

TEST_F(HubTest, TheProcessesOwnAlarmsJoinTheCabinStateUntilCleared) {
  Hub& hub = start();
  hub.raise_alarm(cabin::HUB_ALARM_STATE_FILE, "/x/hub.db.flight-state.json: No space", kT0);
  EXPECT_TRUE(carries_alarm(hub.tick(kT0 + 1'000), cabin::HUB_ALARM_STATE_FILE));
  hub.clear_alarm(cabin::HUB_ALARM_STATE_FILE, kT0 + 2'000);
  EXPECT_FALSE(carries_alarm(hub.tick(kT0 + 3'000), cabin::HUB_ALARM_STATE_FILE));
  EXPECT_TRUE(hub.status(kT0 + 3'000)["alarms"].empty());
}

cabin::CalibrationRequest calibration_request(const std::string& seat, const std::string& id) {
  cabin::CalibrationRequest q;
  q.seat_id(seat);
  q.request_id(id);
  q.mat_name("thesis");
  q.agent_time_ms(kT0);
  return q;
}

TEST_F(HubTest, ACalibrationSetIsStoredOnceAndAckedWithItsVersionEvenWhenResent) {
  Hub& hub = start();
  const cabin::CalibrationSetMsg set = proto::make_calibration_set(
      "7B", "7B-1-1", kT0 - 1000, proto::minimal_calibration_json("thesis", "normalized seat 7B"));
  for (int i = 0; i < 3; ++i) {
    const HubOutput out = hub.on_calibration_set(set, kT0 + 100 * i);
    ASSERT_EQ(out.calibration_acks.size(), 1U) << "send " << i;
    EXPECT_TRUE(out.calibration_acks[0].stored());
    EXPECT_EQ(out.calibration_acks[0].version(), 1U);
    EXPECT_EQ(out.calibration_acks[0].set_id().to_string(), "7B-1-1-cal");
    EXPECT_EQ(proto::validate(out.calibration_acks[0]), "");
  }
  auto versions = store_->calibration_versions("7B");
  ASSERT_TRUE(versions.ok()) << versions.to_string();
  ASSERT_EQ(versions->size(), 1U);
  EXPECT_EQ((*versions)[0].set_id, "7B-1-1-cal");
  EXPECT_EQ(hub.counters().calibrations_stored, 1U);
  EXPECT_EQ(hub.counters().calibrations_duplicate, 2U);
  // A second set is version 2; the audit names the procedure's record.
  (void)hub.on_calibration_set(
      proto::make_calibration_set("7B", "7B-1-2", kT0, proto::minimal_calibration_json()),
      kT0 + 500);
  ASSERT_EQ(store_->calibration_versions("7B")->size(), 2U);
  storage::AuditFilter f;
  f.kind = std::string(storage::audit_kind::kCalibration);
  auto audit = store_->audit(f);
  ASSERT_TRUE(audit.ok());
  ASSERT_EQ(audit->size(), 2U);
  EXPECT_EQ(json::parse((*audit)[0].detail)["record_id"], "7B-1-1");
  EXPECT_EQ(json::parse((*audit)[1].detail)["version"], 2);
}

TEST_F(HubTest, TheSameSetIdWithOtherContentIsRefusedAndTheStoredOneKept) {
  Hub& hub = start();
  (void)hub.on_calibration_set(
      proto::make_calibration_set("7B", "7B-1-1", kT0, proto::minimal_calibration_json()), kT0);
  const HubOutput out = hub.on_calibration_set(
      proto::make_calibration_set("7B", "7B-1-1", kT0,
                                  proto::minimal_calibration_json("thesis", "sample", 1.25)),
      kT0 + 100);
  ASSERT_EQ(out.calibration_acks.size(), 1U);
  EXPECT_FALSE(out.calibration_acks[0].stored()) << "the seat drops it: resending cannot help";
  EXPECT_EQ(hub.counters().calibrations_refused, 1U);
  auto kept = store_->latest_calibration("7B");
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(json::parse(kept->calibration_json)["sensors"][0]["gains"][0], 1.0);
}

TEST_F(HubTest, ARequestIsAnsweredWithTheSeatsLatestStoredSet) {
  Hub& hub = start();
  HubOutput none = hub.on_calibration_request(calibration_request("7B", "7B-5-req"), kT0);
  ASSERT_EQ(none.calibration_restores.size(), 1U);
  EXPECT_FALSE(none.calibration_restores[0].found());
  EXPECT_EQ(none.calibration_restores[0].request_id().to_string(), "7B-5-req");
  EXPECT_NE(none.calibration_restores[0].message().to_string().find("no calibration set stored"),
            std::string::npos);

  clock_ms_ = kT0 + 1000;  // the store's received_ms
  for (const char* record : {"7B-1-1", "7B-1-2"}) {
    (void)hub.on_calibration_set(
        proto::make_calibration_set("7B", record, kT0 - 5000,
                                    proto::minimal_calibration_json("thesis", record)),
        kT0 + 1000);
  }
  const HubOutput out =
      hub.on_calibration_request(calibration_request("7B", "7B-6-req"), kT0 + 2000);
  ASSERT_EQ(out.calibration_restores.size(), 1U);
  const cabin::CalibrationRestore& r = out.calibration_restores[0];
  EXPECT_EQ(proto::validate(r), "");
  EXPECT_TRUE(r.found());
  EXPECT_EQ(r.request_id().to_string(), "7B-6-req");
  EXPECT_EQ(r.set_id().to_string(), "7B-1-2-cal");
  EXPECT_EQ(r.version(), 2U);
  EXPECT_EQ(r.created_ms(), kT0 - 5000);
  EXPECT_EQ(r.received_ms(), kT0 + 1000);
  EXPECT_EQ(json::parse(r.calibration_json().to_string())["id"], "7B-1-2");
  EXPECT_EQ(hub.counters().calibration_requests, 2U);
  EXPECT_EQ(hub.counters().calibrations_restored, 1U);
  // Another seat's sets are not this one's.
  EXPECT_FALSE(hub.on_calibration_request(calibration_request("7C", "7C-1-req"), kT0 + 3000)
                   .calibration_restores[0]
                   .found());
}

cabin::SeatUnit seat_unit(const std::string& seat, const std::string& serial) {
  cabin::SeatUnit u;
  u.seat_id(seat);
  u.unit_serial(serial);
  u.mat_name("thesis");
  u.agent_time_ms(kT0);
  return u;
}

// A set whose document names the unit it was measured on, as a seat with unit_serial makes it.
cabin::CalibrationSetMsg unit_set(const std::string& seat, const std::string& record,
                                  const std::string& serial) {
  json doc = json::parse(proto::minimal_calibration_json("thesis", record));
  doc["unit"] = serial;
  return proto::make_calibration_set(seat, record, kT0 - 5000, doc.dump());
}

TEST_F(HubTest, ASeatUnitIsInstalledOnceAndAuditedAndTheStatusNamesIt) {
  Hub& hub = start();
  (void)hub.on_seat_unit(seat_unit("7B", "SU-A"), kT0);
  (void)hub.on_seat_unit(seat_unit("7B", "SU-A"), kT0 + 100);  // an agent restarted: no change
  auto current = store_->current_installations();
  ASSERT_TRUE(current.ok()) << current.to_string();
  ASSERT_EQ(current->size(), 1U);
  EXPECT_EQ((*current)[0].seat_id, "7B");
  EXPECT_EQ((*current)[0].unit_serial, "SU-A");
  EXPECT_EQ((*current)[0].from_ms, kT0);
  EXPECT_EQ(hub.counters().units_installed, 1U);
  EXPECT_EQ(hub.status(kT0 + 200)["seats"][0]["unit"], "SU-A");

  // The unit moves to 9C, a new one comes to 7B: both audited, with what each ended.
  (void)hub.on_seat_unit(seat_unit("9C", "SU-A"), kT0 + 1000);
  (void)hub.on_seat_unit(seat_unit("7B", "SU-B"), kT0 + 2000);
  storage::AuditFilter f;
  f.kind = std::string(storage::audit_kind::kUnitInstalled);
  auto audit = store_->audit(f);
  ASSERT_TRUE(audit.ok());
  ASSERT_EQ(audit->size(), 3U);
  const json moved = json::parse((*audit)[1].detail);
  EXPECT_EQ(moved["installation"]["seat"], "9C");
  ASSERT_EQ(moved["ended"].size(), 1U);
  EXPECT_EQ(moved["ended"][0]["seat"], "7B");
  EXPECT_EQ(moved["ended"][0]["to_ms"], kT0 + 1000);
  auto history = store_->unit_history("SU-A");
  ASSERT_TRUE(history.ok());
  EXPECT_EQ(history->size(), 2U);

  // A unit serial that breaks the rule is rejected before anything is stored.
  (void)hub.on_seat_unit(seat_unit("11D", "su a"), kT0 + 3000);
  EXPECT_EQ(hub.counters().rejected, 1U);
  EXPECT_EQ(store_->current_installations()->size(), 2U);
}

TEST_F(HubTest, ASeatGetsItsUnitsOwnSetBackWhereverTheUnitWasMeasured) {
  Hub& hub = start();
  (void)hub.on_seat_unit(seat_unit("7B", "SU-A"), kT0);
  (void)hub.on_calibration_set(unit_set("7B", "7B-1-1", "SU-A"), kT0 + 10);
  // SU-A moves to 9C and SU-B takes its place at 7B.
  (void)hub.on_seat_unit(seat_unit("9C", "SU-A"), kT0 + 1000);
  (void)hub.on_seat_unit(seat_unit("7B", "SU-B"), kT0 + 1001);
  HubOutput at_9c = hub.on_calibration_request(calibration_request("9C", "9C-1-req"), kT0 + 2000);
  ASSERT_EQ(at_9c.calibration_restores.size(), 1U);
  EXPECT_TRUE(at_9c.calibration_restores[0].found());
  EXPECT_EQ(at_9c.calibration_restores[0].set_id().to_string(), "7B-1-1-cal");
  // 7B's own set belongs to SU-A, measured on another mat: SU-B gets none.
  HubOutput at_7b = hub.on_calibration_request(calibration_request("7B", "7B-2-req"), kT0 + 2000);
  ASSERT_EQ(at_7b.calibration_restores.size(), 1U);
  EXPECT_FALSE(at_7b.calibration_restores[0].found());
  EXPECT_EQ(at_7b.calibration_restores[0].message().to_string(),
            "no calibration set stored for unit SU-B");

  // A restarted hub knows the installations from the database.
  Hub& again = start();
  at_9c = again.on_calibration_request(calibration_request("9C", "9C-2-req"), kT0 + 3000);
  ASSERT_EQ(at_9c.calibration_restores.size(), 1U);
  EXPECT_EQ(at_9c.calibration_restores[0].set_id().to_string(), "7B-1-1-cal");
}

// What gate-sync hands the hub for a unit's set measured on another aircraft.
json imported(const std::string& set_id, const std::string& unit, std::int64_t created_ms,
              double gain = 1.0) {
  json doc = json::parse(proto::minimal_calibration_json("thesis", set_id, gain));
  doc["unit"] = unit;
  return json{{"aircraft_id", "C-GSEA"},  {"set_id", set_id},
              {"seat_id", "12C"},         {"unit", unit},
              {"format_version", 1},      {"mat_name", "thesis"},
              {"created_ms", created_ms}, {"calibration_json", doc.dump()}};
}

cabin_hub::Reply import_set(Hub& hub, const json& set, std::int64_t now_ms) {
  return hub.handle_request(
      json{{"cmd", "import_calibration"}, {"actor", "gate-sync"}, {"set", set}}, now_ms);
}

TEST_F(HubTest, AUnitsSetFromAnotherAircraftIsStoredUnderItsOriginAndRestoredToItsSeat) {
  Hub& hub = start();
  // This hub's own set of 12C has the same seat-made id as the one from C-GSEA.
  (void)hub.on_seat_unit(seat_unit("12C", "SU-X"), kT0);
  (void)hub.on_calibration_set(unit_set("12C", "12C-1-1", "SU-X"), kT0 + 10);
  (void)hub.on_seat_unit(seat_unit("3B", "SU-M"), kT0 + 20);

  cabin_hub::Reply queued = import_set(hub, imported("12C-1-1-cal", "SU-M", kT0 - 1000), kT0 + 100);
  ASSERT_TRUE(queued.ok()) << queued.message;
  EXPECT_EQ(queued.result["outcome"], "queued");
  EXPECT_EQ(queued.result["set_id"], "C-GSEA/12C-1-1-cal");
  EXPECT_EQ(queued.result["seat"], "3B");
  HubOutput at_3b = hub.on_calibration_request(calibration_request("3B", "3B-1-req"), kT0 + 200);
  ASSERT_EQ(at_3b.calibration_restores.size(), 1U);
  EXPECT_TRUE(at_3b.calibration_restores[0].found());
  EXPECT_EQ(at_3b.calibration_restores[0].set_id().to_string(), "C-GSEA/12C-1-1-cal");
  EXPECT_EQ(json::parse(at_3b.calibration_restores[0].calibration_json().to_string())["unit"],
            "SU-M");
  // The hub's own set under the seat-made id is untouched, and still 12C's.
  EXPECT_EQ(store_->latest_calibration("12C")->set_id, "12C-1-1-cal");
  EXPECT_EQ(store_->latest_calibration("12C")->unit_serial, "SU-X");
  auto audited = store_->audit({.kind = std::string(storage::audit_kind::kCalibration)});
  ASSERT_TRUE(audited.ok());
  ASSERT_EQ(audited->size(), 2U);
  EXPECT_EQ(audited->back().actor, "gate-sync");
  EXPECT_NE(audited->back().detail.find("imported_from"), std::string::npos);

  // Handed over again: held. An older set of the unit: not newer than what 3B gets.
  EXPECT_EQ(
      import_set(hub, imported("12C-1-1-cal", "SU-M", kT0 - 1000), kT0 + 300).result["outcome"],
      "duplicate");
  EXPECT_EQ(
      import_set(hub, imported("12C-0-9-cal", "SU-M", kT0 - 5000), kT0 + 300).result["outcome"],
      "not_newer");
  // Another document under the same id: kept as it was, reported as a finding.
  cabin_hub::Reply other =
      import_set(hub, imported("12C-1-1-cal", "SU-M", kT0 - 1000, 0.5), kT0 + 400);
  ASSERT_TRUE(other.ok()) << other.message;
  EXPECT_EQ(other.result["outcome"], "conflict");
  auto versions = store_->calibration_versions("3B");
  ASSERT_TRUE(versions.ok());
  EXPECT_EQ(versions->size(), 1U);
  EXPECT_EQ(json::parse(store_->latest_unit_calibration("SU-M")->calibration_json),
            json::parse(imported("12C-1-1-cal", "SU-M", 0)["calibration_json"].get<std::string>()));
  EXPECT_EQ(store_->audit({.kind = std::string(storage::audit_kind::kFinding)})->size(), 1U);

  // Refused, saying why: a unit not installed here, a document of another unit, an id with '/'.
  cabin_hub::Reply absent = import_set(hub, imported("9A-1-1-cal", "SU-Q", kT0), kT0 + 500);
  EXPECT_FALSE(absent.ok());
  EXPECT_NE(absent.message.find("not installed"), std::string::npos) << absent.message;
  json wrong_unit = imported("9A-1-2-cal", "SU-M", kT0);
  wrong_unit["unit"] = "SU-X";
  cabin_hub::Reply mismatch = import_set(hub, wrong_unit, kT0 + 500);
  EXPECT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.message.find("does not name unit"), std::string::npos) << mismatch.message;
  cabin_hub::Reply slash = import_set(hub, imported("a/b", "SU-M", kT0), kT0 + 500);
  EXPECT_FALSE(slash.ok());
  EXPECT_NE(slash.message.find("set_id"), std::string::npos) << slash.message;
  EXPECT_EQ(store_->calibration_versions("3B")->size(), 1U);
}

TEST_F(HubTest, ARequestWaitsForTheSeatsUnitWhenItsSetWasMeasuredOnANamedUnit) {
  Hub& hub = start();
  (void)hub.on_calibration_set(unit_set("11D", "11D-1-1", "SU-C"), kT0);
  // The request arrived before the seat's SeatUnit: unanswered, the seat asks again.
  EXPECT_TRUE(hub.on_calibration_request(calibration_request("11D", "11D-1-req"), kT0 + 100)
                  .calibration_restores.empty());
  EXPECT_TRUE(logged("calibration_request_waits_for_unit"));
  (void)hub.on_seat_unit(seat_unit("11D", "SU-C"), kT0 + 200);
  const HubOutput out =
      hub.on_calibration_request(calibration_request("11D", "11D-1-req"), kT0 + 1100);
  ASSERT_EQ(out.calibration_restores.size(), 1U);
  EXPECT_TRUE(out.calibration_restores[0].found());
  // A request from a new position, before its SeatUnit: "none" at first, then the unit's set
  // as soon as the hub learns which unit sits there.
  const HubOutput none =
      hub.on_calibration_request(calibration_request("13E", "13E-1-req"), kT0 + 2000);
  ASSERT_EQ(none.calibration_restores.size(), 1U);
  EXPECT_FALSE(none.calibration_restores[0].found());
  const HubOutput installed = hub.on_seat_unit(seat_unit("13E", "SU-C"), kT0 + 2100);
  ASSERT_EQ(installed.calibration_restores.size(), 1U);
  EXPECT_TRUE(installed.calibration_restores[0].found());
  EXPECT_EQ(installed.calibration_restores[0].request_id().to_string(), "13E-1-req");
  EXPECT_EQ(installed.calibration_restores[0].set_id().to_string(), "11D-1-1-cal");
  // A set that names no unit (made before units were named) goes to a seat that names none.
  (void)hub.on_calibration_set(
      proto::make_calibration_set("12C", "12C-1-1", kT0, proto::minimal_calibration_json()), kT0);
  EXPECT_TRUE(hub.on_calibration_request(calibration_request("12C", "12C-1-req"), kT0 + 100)
                  .calibration_restores[0]
                  .found());
}

TEST_F(HubTest, ABusyDatabaseKeepsTheCalibrationSetUntilItIsStored) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("7B", 1), kT0);
  (void)hub.tick(kT0);
  ASSERT_NO_FATAL_FAILURE(hold_write_lock());
  HubOutput out = hub.on_calibration_set(
      proto::make_calibration_set("7B", "7B-9-9", kT0, proto::minimal_calibration_json()),
      kT0 + 100);
  EXPECT_TRUE(out.calibration_acks.empty()) << "not stored, so not acknowledged";
  EXPECT_GT(hub.pending_writes(), 0U);
  ASSERT_NO_FATAL_FAILURE(release_write_lock());
  out = hub.tick(kT0 + 10'000);
  ASSERT_EQ(out.calibration_acks.size(), 1U);
  EXPECT_TRUE(out.calibration_acks[0].stored());
  EXPECT_EQ(store_->calibration_versions("7B")->size(), 1U);
}

// A database the hub cannot read is not "nothing stored": the request stays unanswered, so the
// seat keeps asking instead of settling on its factory default.
TEST_F(HubTest, ARequestTheDatabaseCannotAnswerIsLeftForTheSeatToRepeat) {
  Hub& hub = start();
  auto other = storage::Database::open(path_);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(other->exec_script("DROP TABLE calibration_sets;", "test: damage the database").ok());
  const HubOutput out = hub.on_calibration_request(calibration_request("7B", "7B-5-req"), kT0);
  EXPECT_TRUE(out.calibration_restores.empty());
  EXPECT_EQ(hub.counters().calibration_requests, 1U);
}

TEST_F(HubTest, InvalidCalibrationMessagesAreDroppedAndCounted) {
  Hub& hub = start();
  cabin::CalibrationSetMsg bad = proto::make_calibration_set(
      "12C", "12C-1-1", kT0, proto::minimal_calibration_json("thesis", "x", std::nan("")));
  EXPECT_TRUE(hub.on_calibration_set(bad, kT0).empty());
  EXPECT_NE(hub.counters().last_rejection.find("sensors[0].gains[0] is null"), std::string::npos)
      << hub.counters().last_rejection;
  EXPECT_TRUE(hub.on_calibration_request(calibration_request("12Z", "12Z-1-req"), kT0).empty());
  EXPECT_EQ(hub.counters().rejected, 2U);
  EXPECT_FALSE(store_->seat("12C").ok()) << "a rejected set does not register its seat";
}

TEST_F(HubTest, CommandsForUnknownSeatsAreRefused) {
  Hub& hub = start();
  EXPECT_EQ(hub.start_maintenance("99K", "zero_check", "tech", kT0).error,
            RequestError::kUnknownSeat);
  EXPECT_EQ(hub.assign_passenger("99K", "p-1", std::nullopt, std::nullopt, "crew", kT0).error,
            RequestError::kUnknownSeat);
  EXPECT_EQ(hub.start_maintenance("12Z", "zero_check", "tech", kT0).error,
            RequestError::kBadRequest)
      << "not a seat id at all";
  const cabin_hub::Reply r =
      hub.handle_request({{"cmd", "maintain"}, {"seat", "99K"}, {"kind", "zero_check"}}, kT0);
  EXPECT_EQ(r.error, RequestError::kUnknownSeat);
  EXPECT_NE(r.message.find("99K"), std::string::npos) << r.message;
}

TEST_F(HubTest, MaintenanceStartsOnAKnownSeatButWaitsForTheLockoutToEnd) {
  Hub& hub = start();
  (void)hub.on_seat_status(status("12C", 1), kT0);
  cabin_hub::Reply r = hub.start_maintenance("12C", "recalibrate", "tech", kT0 + 10);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.output.commands.size(), 1U);
  EXPECT_EQ(r.output.commands[0].kind(), cabin::CMD_START_MAINTENANCE);
  EXPECT_EQ(r.output.commands[0].maintenance(), cabin::MAINT_RECALIBRATE);
  EXPECT_EQ(hub.start_maintenance("12C", "defrost", "tech", kT0).error, RequestError::kBadRequest);
  ASSERT_TRUE(hub.request_lockout(true, "turbulence", "crew", kT0 + 20).ok());
  EXPECT_EQ(hub.start_maintenance("12C", "zero_check", "tech", kT0 + 30).error,
            RequestError::kRefused);

  cabin::CommandResult result;
  result.seat_id("12C");
  result.command_id(r.output.commands[0].command_id());
  result.kind(cabin::CMD_START_MAINTENANCE);
  result.ok(true);
  result.agent_time_ms(kT0);
  (void)hub.on_command_result(result, kT0 + 40);
  EXPECT_EQ(seat_json(kT0 + 50, "12C")["last_command"]["ok"], true);
}

TEST_F(HubTest, InvalidMessagesAreDroppedAndCounted) {
  Hub& hub = start();
  cabin::SeatStatus nan_status = status("12C", 1);
  nan_status.air_spring_kpa({std::numeric_limits<float>::quiet_NaN(), 0.0F});
  EXPECT_TRUE(hub.on_seat_status(nan_status, kT0).empty());
  EXPECT_TRUE(hub.on_seat_status(status("12Z", 1), kT0).empty()) << "no letter Z in a cabin";
  cabin::MaintenanceRecord no_id = record("12C", "");
  EXPECT_TRUE(hub.on_maintenance_record(no_id, kT0).acks.empty());
  EXPECT_EQ(hub.counters().rejected, 3U);
  EXPECT_NE(hub.counters().last_rejection.find("record_id"), std::string::npos)
      << hub.counters().last_rejection;
  EXPECT_EQ(hub.start_maintenance("12C", "zero_check", "tech", kT0).error,
            RequestError::kUnknownSeat)
      << "a rejected status does not register its seat";
  EXPECT_TRUE(logged("message_rejected"));
}

TEST_F(HubTest, AnIllegalPhaseIsRefusedWithThePhasesThatAreAllowed) {
  Hub& hub = start();
  cabin_hub::Reply r = hub.request_phase("takeoff", "crew", kT0);
  EXPECT_EQ(r.error, RequestError::kRefused);
  EXPECT_NE(r.message.find("boarding -> takeoff is not allowed"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("taxi_out"), std::string::npos) << r.message;
  EXPECT_EQ(hub.request_phase("hover", "crew", kT0).error, RequestError::kBadRequest);
  cabin_hub::Reply taxi = hub.request_phase("taxi-out", "crew", kT0 + 10);
  ASSERT_TRUE(taxi.ok()) << taxi.message;
  EXPECT_EQ(taxi.result["lockout"]["reason"], "taxi");
  ASSERT_EQ(taxi.output.states.size(), 1U);
  EXPECT_EQ(taxi.output.states[0].lockout_reason(), cabin::LOCKOUT_TAXI);
}

TEST_F(HubTest, ARestartedHubGoesOnFromItsPhaseCrewLockoutAndSeq) {
  {
    Hub& hub = start();
    ASSERT_TRUE(hub.request_phase("taxi_out", "crew", kT0 + 1).ok());
    ASSERT_TRUE(hub.request_phase("takeoff", "crew", kT0 + 2).ok());
    ASSERT_TRUE(hub.request_phase("climb", "crew", kT0 + 3).ok());
    ASSERT_TRUE(hub.request_lockout(true, "turbulence", "crew", kT0 + 4).ok());
  }
  const std::uint32_t before = hub_->lockout().seq;
  Hub& again = start();
  EXPECT_EQ(again.phase(), cabin_hub::FlightPhase::kClimb);
  EXPECT_TRUE(again.lockout().active);
  EXPECT_EQ(again.lockout().reason, cabin_hub::LockoutReason::kTurbulence);
  EXPECT_GT(again.lockout().seq, before) << "a new order every seat must acknowledge";
}

// The tester's case: the lockout went out while the database was write-locked, so its audit row
// was still queued when the hub died. The saved flight state has it.
TEST_F(HubTest, TheSavedFlightStateWinsOverAnAuditLogThatLags) {
  HubConfig config;
  config.write_behind = true;
  cabin_hub::FlightState seen;
  {
    Hub& hub = start(config);
    (void)hub.write_queued(kT0);
    hold_write_lock();
    const cabin_hub::Reply on = hub.request_lockout(true, "emergency", "crew", kT0 + 1);
    ASSERT_TRUE(on.ok()) << on.message;
    (void)hub.write_queued(kT0 + 2);
    EXPECT_GT(hub.pending_writes(), 0U) << "the audit row waits for the lock";
    seen = hub.flight_state();
    EXPECT_EQ(seen.crew, cabin_hub::LockoutReason::kEmergency);
    EXPECT_TRUE(seen.lockout_active);
    hub_.reset();  // killed: the queued rows are lost
    release_write_lock();
  }
  Hub& from_trail = start();
  EXPECT_FALSE(from_trail.lockout().active) << "the audit log alone lost the lockout";

  Hub& again = start({}, {.saved = seen, .saved_damaged = false});
  EXPECT_TRUE(again.lockout().active);
  EXPECT_EQ(again.lockout().reason, cabin_hub::LockoutReason::kEmergency);
  EXPECT_GT(again.lockout().seq, seen.lockout_seq);
  ASSERT_EQ(first_.states.size(), 1U);
  EXPECT_TRUE(first_.states[0].lockout_active());
  EXPECT_EQ(first_.states[0].lockout_reason(), cabin::LOCKOUT_EMERGENCY);
}

TEST_F(HubTest, ASavedStateWithoutALockoutReleasesOneTheAuditLogStillHas) {
  cabin_hub::FlightState released;
  {
    Hub& hub = start();
    ASSERT_TRUE(hub.request_lockout(true, "turbulence", "crew", kT0 + 1).ok());
    hold_write_lock();
    ASSERT_TRUE(hub.request_lockout(false, "", "crew", kT0 + 2).ok());
    released = hub.flight_state();
    hub_.reset();
    release_write_lock();
  }
  Hub& again = start({}, {.saved = released, .saved_damaged = false});
  EXPECT_FALSE(again.lockout().active) << "the seats were last told: no lockout";
  EXPECT_EQ(again.phase(), cabin_hub::FlightPhase::kBoarding);
}

TEST_F(HubTest, ADamagedSavedStateStartsFromTheAuditLogWithACrewLockout) {
  {
    Hub& hub = start();
    ASSERT_TRUE(hub.request_phase("taxi_out", "crew", kT0 + 1).ok());
    ASSERT_TRUE(hub.request_phase("takeoff", "crew", kT0 + 2).ok());
    ASSERT_TRUE(hub.request_phase("climb", "crew", kT0 + 3).ok());
  }
  Hub& again = start({}, {.saved = std::nullopt, .saved_damaged = true});
  EXPECT_EQ(again.phase(), cabin_hub::FlightPhase::kClimb);
  EXPECT_TRUE(again.lockout().active) << "unsure what the seats saw: locked out";
  EXPECT_EQ(again.lockout().reason, cabin_hub::LockoutReason::kCrew);
  EXPECT_TRUE(again.request_lockout(false, "", "crew", kT0 + 4).ok()) << "the crew can release it";
}

TEST(FlightStateText, RoundTripsAndRefusesWhatIsNotAState) {
  const cabin_hub::FlightState state{.phase = cabin_hub::FlightPhase::kCruise,
                                     .crew = cabin_hub::LockoutReason::kTurbulence,
                                     .lockout_seq = 4'000'000'000U,
                                     .lockout_active = true,
                                     .lockout_reason = cabin_hub::LockoutReason::kTurbulence};
  const cabin_hub::FlightStateRead back =
      cabin_hub::parse_flight_state(cabin_hub::flight_state_json(state));
  ASSERT_TRUE(back.state.has_value()) << back.error;
  EXPECT_EQ(*back.state, state);
  for (const char* bad :
       {"", "{", "[]", R"({"format":2})", R"({"format":"1"})", R"({"format":null})",
        R"({"format":1e999})",
        R"({"format":1,"phase":"orbit","crew_lockout":"none","lockout_seq":1,)"
        R"("lockout_active":false,"lockout_reason":"none"})",
        R"({"format":1,"phase":"cruise","crew_lockout":"taxi","lockout_seq":1,)"
        R"("lockout_active":true,"lockout_reason":"taxi"})",
        R"({"format":1,"phase":"cruise","crew_lockout":"none","lockout_seq":-1,)"
        R"("lockout_active":false,"lockout_reason":"none"})",
        R"({"format":1,"phase":"cruise","crew_lockout":"none","lockout_seq":1})"}) {
    const cabin_hub::FlightStateRead read = cabin_hub::parse_flight_state(bad);
    EXPECT_FALSE(read.state.has_value()) << bad;
    EXPECT_FALSE(read.error.empty()) << bad;
  }
}

TEST_F(HubTest, ControlRequestsAreCheckedBeforeAnythingHappens) {
  Hub& hub = start();
  EXPECT_EQ(hub.handle_request({{"cmd", "fly"}}, kT0).error, RequestError::kBadRequest);
  EXPECT_EQ(hub.handle_request({{"cmd", "lockout"}, {"on", true}}, kT0).error,
            RequestError::kBadRequest)
      << "lockout on needs a reason";
  EXPECT_EQ(
      hub.handle_request({{"cmd", "phase"}, {"phase", "taxi_out"}, {"force", true}}, kT0).error,
      RequestError::kBadRequest)
      << "unknown keys are refused";
  EXPECT_EQ(hub.handle_request({{"cmd", "lockout"}, {"on", false}}, kT0).error,
            RequestError::kRefused)
      << "no crew lockout to release";
  EXPECT_EQ(hub.phase(), cabin_hub::FlightPhase::kBoarding);
  const cabin_hub::Reply s = hub.handle_request({{"cmd", "status"}}, kT0);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.result["phase"], "boarding");
}

TEST_F(HubTest, AControlRequestsAuditEntryNamesTheCallerBesideTheActor) {
  Hub& hub = start();
  const json caller = {{"uid", 1001}, {"gid", 1002}, {"pid", 4242}};
  ASSERT_TRUE(
      hub.handle_request(
             {{"cmd", "lockout"}, {"on", true}, {"reason", "turbulence"}, {"actor", "crew:FA2"}},
             kT0, caller)
          .ok());
  cabin_hub::HubOutput out;
  ASSERT_TRUE(hub.flush_now(kT0, out));
  storage::AuditFilter f;
  f.kind = std::string(storage::audit_kind::kLockout);
  auto trail = store_->audit(f);
  ASSERT_TRUE(trail.ok());
  bool found = false;
  for (const auto& e : *trail) {
    if (e.actor != "crew:FA2") continue;
    found = true;
    EXPECT_EQ(json::parse(e.detail)["peer"], caller) << e.detail;
  }
  EXPECT_TRUE(found);
  // A request without a caller (a test, a tool in process) has no peer in its entry.
  ASSERT_TRUE(
      hub.handle_request({{"cmd", "lockout"}, {"on", false}, {"actor", "crew:FA3"}}, kT0).ok());
  ASSERT_TRUE(hub.flush_now(kT0, out));
  trail = store_->audit(f);
  for (const auto& e : *trail) {
    if (e.actor == "crew:FA3") {
      EXPECT_FALSE(json::parse(e.detail).contains("peer")) << e.detail;
    }
  }
}

}  // namespace
