// A PostgreSQL server of the test's own (started in SetUp, stopped by PID in TearDown, its
// directory removed) with a database "fleet" in it, and a store open on that database.
#pragma once

#include <gtest/gtest.h>

#include <optional>

#include "fleet/fleet_store.hpp"
#include "fleet/local_postgres.hpp"
#include "fleet_test_support.hpp"

namespace fleet_test {

inline fleet::StoreOptions ground_options(fleet::TimeMs now_ms = kNowMs) {
  fleet::StoreOptions options;
  options.now_ms = [now_ms] { return now_ms; };
  return options;
}

class FleetDb : public ::testing::Test {
 protected:
  void SetUp() override {
    auto started = fleet::LocalPostgres::start();
    ASSERT_TRUE(started.ok()) << started.to_string();
    server_.emplace(std::move(*started));
    FLEET_ASSERT_OK(server_->create_database("fleet"));
    auto store = open_store();
    ASSERT_TRUE(store.ok()) << store.to_string();
    store_.emplace(std::move(*store));
  }
  void TearDown() override {
    if (HasFailure() && server_) std::cerr << "postgres log:\n" << server_->log();
    store_.reset();
    server_.reset();  // stops the server by its PID and removes its directory
  }

  fleet::Result<fleet::FleetStore> open_store() const {
    return fleet::FleetStore::open(server_->conninfo("fleet"), ground_options());
  }
  fleet::FleetStore& store() { return *store_; }
  fleet::LocalPostgres& server() { return *server_; }

  std::int64_t count(fleet::ItemKind kind) {
    auto counts = store_->item_counts();
    EXPECT_TRUE(counts.ok()) << counts.to_string();
    return counts.ok() ? counts->at(kind) : -1;
  }

 private:
  std::optional<fleet::LocalPostgres> server_;
  std::optional<fleet::FleetStore> store_;
};

}  // namespace fleet_test
