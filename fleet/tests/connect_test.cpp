// A database that cannot be reached, or that refuses, gives an error that says which and where,
// within the connect timeout; never a hang or a crash.
#include <gtest/gtest.h>

#include <chrono>

#include "fleet/fleet_store.hpp"
#include "fleet_db_fixture.hpp"

using fleet::ErrorCode;

TEST(FleetConnect, NoServerAtTheAddressIsUnreachableNamingIt) {
  // A Unix socket directory with no server in it: nothing can be listening there.
  const auto started = std::chrono::steady_clock::now();
  auto store = fleet::FleetStore::open(
      "host=/tmp/fleet-no-server-here port=5999 dbname=fleet user=fleet", {.connect_timeout_s = 2});
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kUnreachable) << store.to_string();
  EXPECT_NE(store.error().message.find("/tmp/fleet-no-server-here"), std::string::npos)
      << store.error().message;
  EXPECT_NE(store.error().message.find("5999"), std::string::npos) << store.error().message;
  EXPECT_NE(store.error().message.find("no server answered"), std::string::npos)
      << store.error().message;
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(10));
}

TEST(FleetConnect, AClosedLoopbackPortIsUnreachable) {
  auto server = fleet::LocalPostgres::start();
  ASSERT_TRUE(server.ok()) << server.to_string();
  const std::string conninfo = server->tcp_conninfo();
  server->stop();  // its port is now free and closed
  auto store = fleet::FleetStore::open(conninfo, {.connect_timeout_s = 2});
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kUnreachable) << store.to_string();
  EXPECT_NE(store.error().message.find("127.0.0.1"), std::string::npos) << store.error().message;
}

TEST(FleetConnect, AMissingDatabaseIsRefused) {
  auto server = fleet::LocalPostgres::start();
  ASSERT_TRUE(server.ok()) << server.to_string();
  auto store = fleet::FleetStore::open(server->conninfo("no_such_db"));
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kRefused) << store.to_string();
  EXPECT_NE(store.error().message.find("no_such_db"), std::string::npos) << store.error().message;
}

TEST(FleetConnect, AMalformedConnectionStringIsAnInvalidArgument) {
  auto store = fleet::FleetStore::open("hots=/tmp");
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kInvalidArgument) << store.to_string();
}

TEST(FleetConnect, ALostServerWhileConnectedIsUnreachable) {
  auto server = fleet::LocalPostgres::start();
  ASSERT_TRUE(server.ok()) << server.to_string();
  FLEET_ASSERT_OK(server->create_database("fleet"));
  auto store = fleet::FleetStore::open(server->conninfo("fleet"));
  ASSERT_TRUE(store.ok()) << store.to_string();
  server->stop();
  auto report = store->ingest(fleet_test::mixed_batch(1, 1));
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.code(), ErrorCode::kUnreachable) << report.to_string();
}
