// Lockout compliance: which seats acknowledged, which are physically compliant, late, missing and
// silent seats, in simulated time.
#include "hub_core/compliance.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace cabin_hub {
namespace {

std::string seat_name(int i) { return std::to_string(1 + i / 6) + static_cast<char>('A' + i % 6); }

SeatLockoutStatus obeying(const std::string& id, std::uint32_t seq) {
  return {id, seq, /*compressor_off=*/true, /*lockout_compliant=*/true};
}

TEST(ComplianceTracker, AllThirtySeatsComplyAndTheirLatenciesAreKept) {
  ComplianceTracker tracker;
  for (int i = 0; i < 30; ++i) tracker.expect_seat(seat_name(i));
  tracker.on_lockout(5, true, 1000);
  for (int i = 0; i < 30; ++i) tracker.on_status(obeying(seat_name(i), 5), 1000 + 10 + i);
  const ComplianceReport r = tracker.report(1100);
  EXPECT_EQ(r.lockout_seq, 5u);
  EXPECT_EQ(r.seats, 30u);
  EXPECT_EQ(r.acknowledged, 30u);
  EXPECT_EQ(r.compliant, 30u);
  EXPECT_TRUE(r.all_compliant());
  EXPECT_TRUE(r.silent.empty());
  const auto seats = tracker.seats(1100);
  ASSERT_EQ(seats.size(), 30u);
  for (const SeatCompliance& s : seats) {
    ASSERT_TRUE(s.ack_latency_ms.has_value());
    EXPECT_GE(*s.ack_latency_ms, 10);
    EXPECT_LE(*s.ack_latency_ms, 39);
  }
}

TEST(ComplianceTracker, LateMissingAndSilentSeats) {
  // t = 0: three seats report with the old seq. t = 1 s: lockout seq 2.
  // 1A acknowledges at 1.2 s and is compliant at 3 s (its air-springs took time to vent);
  // 1B acknowledges but keeps its compressor on -> not acknowledged; 1C stops talking;
  // 1D is in the layout but never heard.
  ComplianceTracker tracker;
  tracker.expect_seat("1D");
  tracker.on_status({"1A", 1, false, false}, 0);
  tracker.on_status({"1B", 1, false, false}, 0);
  tracker.on_status({"1C", 1, false, false}, 0);
  tracker.on_lockout(2, true, 1000);
  tracker.on_status({"1A", 2, true, false}, 1200);
  tracker.on_status({"1B", 2, false, false}, 1200);

  ComplianceReport r = tracker.report(2000);
  EXPECT_EQ(r.seats, 4u);
  EXPECT_EQ(r.acknowledged, 1u);  // 1A only
  EXPECT_EQ(r.compliant, 0u);
  EXPECT_EQ(r.pending.size(), 4u);
  EXPECT_EQ(r.longest_pending_ms, 1000);
  EXPECT_EQ(r.silent, std::vector<std::string>{"1D"});  // 1C's last word is 2 s old: not yet

  tracker.on_status({"1A", 2, true, true}, 3000);
  tracker.on_status({"1B", 2, false, false}, 3000);
  r = tracker.report(4500);
  EXPECT_EQ(r.compliant, 1u);
  EXPECT_EQ((std::vector<std::string>{"1C", "1D"}), r.silent);  // 1C silent for 4.5 s
  ASSERT_EQ(r.pending.size(), 3u);
  for (const SeatCompliance& c : r.pending) {
    EXPECT_EQ(c.pending_ms, 3500) << c.seat_id;
    EXPECT_NE(c.seat_id, "1A");
  }
  const auto seats = tracker.seats(4500);
  EXPECT_EQ(seats[0].seat_id, "1A");
  EXPECT_EQ(seats[0].ack_latency_ms, 200);  // acknowledged at 1.2 s
  EXPECT_TRUE(seats[3].never_heard);        // 1D
}

TEST(ComplianceTracker, SilentSeatIsNotCompliantEvenIfItsLastStatusWas) {
  ComplianceTracker tracker;
  tracker.on_lockout(3, true, 0);
  tracker.on_status(obeying("4F", 3), 100);
  EXPECT_TRUE(tracker.report(1000).all_compliant());
  const ComplianceReport r = tracker.report(5000);  // nothing since 100 ms
  EXPECT_FALSE(r.all_compliant());
  EXPECT_EQ(r.silent, std::vector<std::string>{"4F"});
}

TEST(ComplianceTracker, ReleaseOnlyNeedsAcknowledging) {
  ComplianceTracker tracker;
  tracker.on_lockout(4, false, 0);
  tracker.on_status({"2A", 4, false, false}, 50);
  EXPECT_TRUE(tracker.report(100).all_compliant());
}

TEST(ComplianceTracker, NewOrderResetsAcknowledgementsAndOldOrdersAreIgnored) {
  ComplianceTracker tracker;
  tracker.on_lockout(6, true, 0);
  tracker.on_status(obeying("3C", 6), 10);
  tracker.on_lockout(7, true, 1000);  // turbulence replaced by emergency
  EXPECT_FALSE(tracker.report(1001).all_compliant());
  tracker.on_lockout(6, true, 1002);  // late duplicate of the old order
  EXPECT_EQ(tracker.report(1003).lockout_seq, 7u);
  tracker.on_status(obeying("3C", 7), 1030);
  EXPECT_TRUE(tracker.report(1040).all_compliant());
  EXPECT_EQ(tracker.seats(1040)[0].ack_latency_ms, 30);
}

TEST(ComplianceTracker, SeatAheadOfTheHubCountsAsAcknowledged) {
  // A seat that already reports seq 9 (the hub restarted and learns its order late).
  ComplianceTracker tracker;
  tracker.on_status(obeying("5B", 9), 0);
  tracker.on_lockout(9, true, 10);
  EXPECT_TRUE(tracker.report(20).all_compliant());
}

TEST(ComplianceTracker, NoSeatsIsNotAllCompliant) {
  ComplianceTracker tracker;
  tracker.on_lockout(1, true, 0);
  EXPECT_FALSE(tracker.report(0).all_compliant());
}

}  // namespace
}  // namespace cabin_hub
