// The partitions each role writes and reads, and the checks a reader makes of a sample's writer.
#include "proto/roles.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(Roles, EachRoleWritesInItsOwnPartitionAndReadsItsPeers) {
  const proto::Partitions hub = proto::partitions_of(proto::Role::kHub, "");
  EXPECT_EQ(hub.publish, "hub");
  EXPECT_THAT(hub.subscribe, ElementsAre("seat-*"));
  const proto::Partitions seat = proto::partitions_of(proto::Role::kSeat, "12C");
  EXPECT_EQ(seat.publish, "seat-12C");
  EXPECT_THAT(seat.subscribe, ElementsAre("hub"));
  const proto::Partitions observer = proto::partitions_of(proto::Role::kObserver, "");
  EXPECT_THAT(observer.subscribe, ElementsAre("hub", "seat-*"));
  const proto::Partitions open = proto::partitions_of(proto::Role::kOpen, "");
  EXPECT_TRUE(open.publish.empty());
  EXPECT_TRUE(open.subscribe.empty());
}

TEST(Roles, ASeatPartitionNamesOneSeat) {
  EXPECT_EQ(proto::seat_of_partition("seat-12C"), "12C");
  EXPECT_EQ(proto::seat_of_partition("seat-*"), "");
  EXPECT_EQ(proto::seat_of_partition("seat-"), "");
  EXPECT_EQ(proto::seat_of_partition("hub"), "");
  EXPECT_EQ(proto::seat_of_partition(""), "");
}

TEST(Roles, TheHubTakesASeatsSamplesOnlyFromThatSeatsWriter) {
  EXPECT_EQ(proto::why_refused(proto::Role::kHub, true, "seat-12C", "12C"), "");
  EXPECT_THAT(proto::why_refused(proto::Role::kHub, true, "seat-12C", "12D"),
              HasSubstr("a sample of seat 12D from seat 12C's writer"));
  EXPECT_THAT(proto::why_refused(proto::Role::kHub, true, "hub", "12C"),
              HasSubstr("not from a seat"));
  EXPECT_THAT(proto::why_refused(proto::Role::kHub, true, "", "12C"),
              HasSubstr("the default partition"));
  EXPECT_THAT(proto::why_refused(proto::Role::kHub, false, "", "12C"),
              HasSubstr("never discovered"));
}

TEST(Roles, ASeatTakesOnlyTheHubsSamples) {
  EXPECT_EQ(proto::why_refused(proto::Role::kSeat, true, "hub", "12C"), "");
  EXPECT_EQ(proto::why_refused(proto::Role::kSeat, true, "hub", ""), "");
  EXPECT_THAT(proto::why_refused(proto::Role::kSeat, true, "seat-12D", ""),
              HasSubstr("not from the hub"));
  EXPECT_THAT(proto::why_refused(proto::Role::kSeat, false, "hub", ""),
              HasSubstr("never discovered"));
}

TEST(Roles, OpenAndObserverReadersAcceptAnyWriter) {
  EXPECT_EQ(proto::why_refused(proto::Role::kOpen, false, "", "12C"), "");
  EXPECT_EQ(proto::why_refused(proto::Role::kObserver, true, "seat-1A", "2B"), "");
}

TEST(Roles, ANodeMustPresentItsRolesIdentity) {
  EXPECT_EQ(proto::node_name(proto::Role::kHub, ""), "cabin-hub");
  EXPECT_EQ(proto::node_name(proto::Role::kSeat, "12C"), "seat-12C");
  EXPECT_TRUE(proto::node_fits_role("seat-12C", proto::Role::kSeat, "12C"));
  EXPECT_FALSE(proto::node_fits_role("seat-12D", proto::Role::kSeat, "12C"));
  EXPECT_FALSE(proto::node_fits_role("seat-12C", proto::Role::kHub, ""));
  EXPECT_TRUE(proto::node_fits_role("crew-1", proto::Role::kObserver, ""));
  EXPECT_TRUE(proto::node_fits_role("tech-2", proto::Role::kObserver, ""));
  EXPECT_FALSE(proto::node_fits_role("seat-1A", proto::Role::kObserver, ""));
}

}  // namespace
