// The seat's outbox file: what it keeps across a restart, and what it does with a damaged file
// (kept aside, never overwritten, reported as a finding for the hub).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/files.hpp"
#include "dds_idl.hpp"
#include "dds_outbox.hpp"
#include "proto/validate.hpp"
#include "test_support/child_process.hpp"

namespace {

using namespace seat_agent;
using nlohmann::json;
namespace fs = std::filesystem;

constexpr std::int64_t kT0 = 1'772'323'200'000;  // 2026-03-01T00:00:00Z

cabin::MaintenanceRecord record(const std::string& id) {
  cabin::MaintenanceRecord r;
  r.seat_id("12C");
  r.record_id(id);
  r.kind(cabin::MAINT_ZERO_CHECK);
  r.started_ms(kT0);
  r.finished_ms(kT0 + 1000);
  r.duration_ms(1000);
  r.passed(true);
  r.summary("zero check passed");
  r.details_json("{}");
  return r;
}

class OutboxTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::unique_tmp_path("outbox-test");
    fs::create_directories(dir_);
    path_ = dir_ + "/12C.outbox.json";
  }
  void TearDown() override { fs::remove_all(dir_); }

  dds_link::Outbox outbox() {
    return dds_link::Outbox(path_, "12C", [this](EventLevel, std::string, std::string text) {
      logged_.push_back(std::move(text));
    });
  }
  std::vector<std::string> kept_aside() const {
    std::vector<std::string> out;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".bad-") != std::string::npos) out.push_back(entry.path().string());
    }
    return out;
  }

  std::string dir_;
  std::string path_;
  std::vector<std::string> logged_;
};

TEST_F(OutboxTest, ARecordOutlivesARestartUntilAcknowledged) {
  {
    auto box = outbox();
    EXPECT_FALSE(box.load(kT0)) << "no file yet is no damage";
    box.add(record("12C-1-1"));
  }
  auto box = outbox();
  EXPECT_FALSE(box.load(kT0 + 1));
  ASSERT_EQ(box.records().size(), 1U);
  cabin::MaintenanceAck ack;
  ack.seat_id("12C");
  ack.record_id("12C-1-1");
  ack.stored(true);
  box.acknowledge(ack);
  auto again = outbox();
  EXPECT_FALSE(again.load(kT0 + 2));
  EXPECT_TRUE(again.records().empty());
  EXPECT_TRUE(kept_aside().empty());
}

TEST_F(OutboxTest, AnUnreadableFileIsKeptAsideAndReportedAsAFinding) {
  const std::string damaged = "{\"seat_id\": \"12C\", \"records\": [{\"seat_id\": \"12C\", \"rec";
  ASSERT_FALSE(common::write_file_atomically(path_, damaged, common::Sync::kNo));
  auto box = outbox();
  const auto damage = box.load(kT0);
  ASSERT_TRUE(damage);
  EXPECT_EQ(damage->what, "not an outbox document");
  EXPECT_EQ(damage->kept_as, path_ + ".bad-" + std::to_string(kT0));
  EXPECT_EQ(common::read_file(damage->kept_as).value_or(""), damaged) << "kept as it was";
  EXPECT_FALSE(fs::exists(path_));
  EXPECT_TRUE(box.records().empty());

  const cabin::MaintenanceRecord finding =
      dds_link::outbox_damage_record(*damage, path_, "12C", "12C-9-1", kT0);
  EXPECT_EQ(proto::validate(finding), "");
  EXPECT_EQ(finding.kind(), cabin::MAINT_FINDING);
  EXPECT_FALSE(finding.passed());
  const json details = json::parse(finding.details_json().to_string());
  EXPECT_EQ(details["finding"], "outbox_damaged");
  EXPECT_EQ(details["kept_as"], damage->kept_as);
}

TEST_F(OutboxTest, ReadableEntriesAreKeptAndTheBadOnesReportedWithTheFileKeptAside) {
  {
    auto box = outbox();
    (void)box.load(kT0);
    box.add(record("12C-1-1"));
    box.add(record("12C-1-2"));
  }
  json doc = json::parse(common::read_file(path_).value());
  doc["records"][1]["finished_ms"] = "soon";       // not a number
  doc["records"].push_back({{"seat_id", "12C"}});  // fields missing
  ASSERT_FALSE(common::write_file_atomically(path_, doc.dump(), common::Sync::kNo));

  auto box = outbox();
  const auto damage = box.load(kT0 + 5);
  ASSERT_TRUE(damage);
  EXPECT_EQ(damage->dropped, 2U);
  ASSERT_EQ(box.records().size(), 1U);
  EXPECT_EQ(box.records()[0].record_id().to_string(), "12C-1-1");
  ASSERT_EQ(kept_aside().size(), 1U);
  auto reread = outbox();
  EXPECT_FALSE(reread.load(kT0 + 6)) << "the readable entries were saved anew";
  EXPECT_EQ(reread.records().size(), 1U);
}

TEST_F(OutboxTest, EachDamageKeepsItsOwnCopy) {
  for (std::int64_t t : {kT0, kT0 + 1000}) {
    ASSERT_FALSE(
        common::write_file_atomically(path_, "garbage " + std::to_string(t), common::Sync::kNo));
    auto box = outbox();
    EXPECT_TRUE(box.load(t));
  }
  EXPECT_EQ(kept_aside().size(), 2U);
}

}  // namespace
