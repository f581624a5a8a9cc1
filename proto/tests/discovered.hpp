// What the discovery tests ask of a participant: whom it has discovered, by name, and a bounded
// wait that polls every 10 ms.
#pragma once

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "proto/dds.hpp"
#include "test_support/child_process.hpp"

namespace proto_test {

template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit) {
  return test_support::wait_until(pred, limit, std::chrono::milliseconds(10));
}

inline bool knows(const proto::Participant& p, const std::string& name) {
  const std::vector<std::string> names = p.discovered_participants();
  return std::find(names.begin(), names.end(), name) != names.end();
}

inline std::string names_of(const proto::Participant& p) {
  std::string out;
  for (const std::string& name : p.discovered_participants()) out += name + " ";
  return out;
}

}  // namespace proto_test
