// What the hub's other threads hand its loop: a seat's message from a Fast DDS listener, a
// control request from the socket's thread. The loop's thread alone touches the Hub and the
// database. Private to cabin_hub_runtime.
//
//   detail::EventQueue queue(stop_flag);
//   queue.push(detail::ReceivedStatus{status, now_ms});           // any thread
//   for (detail::Event& e : queue.wait(next_tick)) handle(e);      // the loop
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "cabinPubSubTypes.h"

namespace cabin_hub::detail {

// A request from cabin-ctl; the socket's thread waits on `answer` for the line to send back.
struct ControlCall {
  nlohmann::json request;  // without its deadline
  std::shared_ptr<std::promise<std::string>> answer;
  nlohmann::json caller;                    // {"uid", "gid", "pid"} from the socket
  std::optional<std::int64_t> deadline_ms;  // wall clock: not run after it
};

// A seat's status with the time the hub's DDS reader delivered it: an acknowledgement counts from
// its arrival, not from when the hub's loop got round to it (as the raw fan-out bench counts).
struct ReceivedStatus {
  cabin::SeatStatus status;
  std::int64_t received_ms = 0;
};

// A calibration set is 32 KiB inline (its bounded JSON): boxed, so every other event stays small.
using CalibrationSetBox = std::shared_ptr<const cabin::CalibrationSetMsg>;

using Event =
    std::variant<ReceivedStatus, cabin::MaintenanceRecord, cabin::CommandResult, CalibrationSetBox,
                 cabin::CalibrationRequest, cabin::SeatUnit, ControlCall>;

// Bounded: a loop held up (a slow disk, a flood of samples) costs at most kMaxEvents events of
// memory. What does not fit is dropped and counted: a seat sends its status again within a
// second and its records until they are acknowledged; a control call is answered busy.
class EventQueue {
 public:
  static constexpr std::size_t kMaxEvents = 8192;

  // wait() also returns as soon as it sees `stop` set (a signal handler cannot notify it, so
  // that is at the latest when the wait times out).
  explicit EventQueue(const std::atomic<bool>& stop) : stop_(stop) {}

  // False when the queue is full (the event is dropped).
  bool push(Event e) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (events_.size() >= kMaxEvents) {
        ++dropped_;
        return false;
      }
      events_.push_back(std::move(e));
    }
    cv_.notify_one();
    return true;
  }
  std::uint64_t dropped() const { return dropped_.load(); }

  // Everything queued, once there is something, stop is set or `until` has passed.
  std::deque<Event> wait(std::chrono::steady_clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_until(lock, until, [&] { return !events_.empty() || stop_.load(); });
    std::deque<Event> out;
    out.swap(events_);
    return out;
  }

 private:
  const std::atomic<bool>& stop_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> events_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace cabin_hub::detail
