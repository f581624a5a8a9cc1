// The seat's serial line on Boost.Asio: opens a device (a real tty or a pseudo-terminal), sets
// the baud rate and 8N1, reads asynchronously into a Decoder, reports a stale link (no good frame
// for a configured time) and reconnects with back-off when the device disappears and returns.
// Nothing here blocks the caller: opening, reading and writing all run on the io_context.
//
//   boost::asio::io_context io;
//   SerialLink link(io, {.device = "/tmp/seat12C", .baud = 115200},
//                   make_decoder(Protocol::kV1));
//   link.on_frame([](const BoardFrame& f) { ... });
//   link.on_state([](LinkState s, std::string_view why) { ... });
//   link.start();
//   io.run();
//
// Not thread-safe: call every member from the thread that runs the io_context.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_bridge/decoder.hpp"

namespace firmware_bridge {

struct SerialLinkConfig {
  std::string device;
  std::uint32_t baud = 115200;
  std::chrono::milliseconds stale_after{500};     // no good frame for this long: stale
  std::chrono::milliseconds reconnect_min{100};   // first retry after a failure
  std::chrono::milliseconds reconnect_max{2000};  // back-off doubles up to this
  std::size_t max_queued_writes = 8;              // older queued commands are dropped beyond
};

enum class LinkState : std::uint8_t {
  kDisconnected,  // device not open (not there yet, unplugged, or failed); retrying
  kConnected,     // open and good frames arriving
  kStale,         // open but no good frame within stale_after
};
std::string_view to_string(LinkState state);

// Why a device cannot be used, in words a technician can act on; nullopt if it looks usable
// (exists and is a terminal). Opens nothing for longer than the check.
std::optional<std::string> check_serial_device(const std::string& path);

struct LinkCounters {
  std::uint64_t opens = 0;  // successful opens (1 + reconnects)
  std::uint64_t open_failures = 0;
  std::uint64_t read_errors = 0;  // read failures that closed the link (unplug)
  std::uint64_t writes = 0;
  std::uint64_t writes_dropped = 0;  // not open, or queue full
};

class SerialLink {
 public:
  using StateCallback = std::function<void(LinkState state, std::string_view why)>;
  // Bytes as they arrive, before decoding (for the thesis protocol's "send after a line end").
  using BytesCallback = std::function<void(std::span<const std::uint8_t> bytes)>;

  SerialLink(boost::asio::io_context& io, SerialLinkConfig config,
             std::unique_ptr<Decoder> decoder);
  ~SerialLink();
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  void on_frame(FrameCallback callback) { on_frame_ = std::move(callback); }
  void on_state(StateCallback callback) { on_state_ = std::move(callback); }
  void on_bytes(BytesCallback callback) { on_bytes_ = std::move(callback); }

  void start();  // first open attempt is posted; returns at once
  void stop();   // closes the port and cancels timers; callbacks stop

  // Queues bytes for an asynchronous write; false (and counted) if the port is not open or the
  // queue is full.
  bool send(std::vector<std::uint8_t> bytes);

  LinkState state() const { return state_; }
  // Writes not yet completed, the one being written included.
  std::size_t queued_writes() const { return write_queue_.size(); }
  const DecoderStats& decoder_stats() const { return decoder_->stats(); }
  const LinkCounters& counters() const { return counters_; }
  const SerialLinkConfig& config() const { return config_; }

 private:
  void try_open();
  void schedule_reconnect(std::string_view why);
  void start_read();
  void start_write();
  void arm_stale_timer();
  void set_state(LinkState state, std::string_view why);
  void close_port();

  boost::asio::io_context& io_;
  SerialLinkConfig config_;
  std::unique_ptr<Decoder> decoder_;
  boost::asio::serial_port port_;
  boost::asio::steady_timer reconnect_timer_;
  boost::asio::steady_timer stale_timer_;
  std::vector<std::uint8_t> read_buffer_;
  std::deque<std::vector<std::uint8_t>> write_queue_;
  bool writing_ = false;
  bool running_ = false;
  std::uint64_t generation_ = 0;  // bumps on every close so late completions are ignored
  std::chrono::milliseconds backoff_;
  std::chrono::steady_clock::time_point last_frame_time_;
  LinkState state_ = LinkState::kDisconnected;
  LinkCounters counters_;
  FrameCallback on_frame_;
  StateCallback on_state_;
  BytesCallback on_bytes_;
  // Completion handlers hold a weak copy: once the link is destroyed they do nothing.
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

}  // namespace firmware_bridge
