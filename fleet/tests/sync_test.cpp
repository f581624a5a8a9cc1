#include "fleet/sync.hpp"

#include <gtest/gtest.h>

#include <vector>

TEST(Sync, ConfirmsUpToTheFirstGap) {
  const std::vector<std::int64_t> stored = {5, 6, 8};
  EXPECT_EQ(fleet::advance_confirmed(4, stored), 6);
}

TEST(Sync, AnEarlyBatchIsConfirmedOnceTheGapIsFilled) {
  EXPECT_EQ(fleet::advance_confirmed(0, std::vector<std::int64_t>{2}), 0);
  EXPECT_EQ(fleet::advance_confirmed(0, std::vector<std::int64_t>{1, 2}), 2);
}

TEST(Sync, NothingAfterLeavesItWhereItWas) {
  EXPECT_EQ(fleet::advance_confirmed(7, {}), 7);
  EXPECT_EQ(fleet::advance_confirmed(7, std::vector<std::int64_t>{3, 7}), 7);
}
