// What the DDS link's parts (the dds_*.hpp files beside this one) share: the link's log and a way
// to write one sample. A part writes through a Write<T> rather than a proto::Publisher, so it
// neither owns nor waits for the DDS entities (DdsCabinLink::Impl makes them in start()).
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include "agent/agent.hpp"

namespace seat_agent::dds_link {

using Clock = std::chrono::steady_clock;
using Log = std::function<void(EventLevel, std::string, std::string)>;  // level, event, text
template <typename T>
using Write = std::function<void(const T&)>;

}  // namespace seat_agent::dds_link
