#include "firmware_bridge/serial_link.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cstring>

namespace firmware_bridge {
namespace asio = boost::asio;

namespace {
constexpr std::size_t kReadBufferBytes = 4096;
}

std::string_view to_string(LinkState state) {
  switch (state) {
    case LinkState::kDisconnected:
      return "disconnected";
    case LinkState::kConnected:
      return "connected";
    case LinkState::kStale:
      return "stale";
  }
  return "unknown";
}

std::optional<std::string> check_serial_device(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    return path + ": " + std::strerror(errno) +
           (errno == ENOENT ? " (is the board plugged in, or the simulator running?)" : "");
  }
  if (!S_ISCHR(info.st_mode)) {
    return path + ": not a serial device (a " +
           (S_ISDIR(info.st_mode) ? std::string("directory") : std::string("regular file")) +
           ", expected a tty or pseudo-terminal)";
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return path + ": cannot open: " + std::strerror(errno);
  const bool is_tty = ::isatty(fd) == 1;
  ::close(fd);
  if (!is_tty) return path + ": a character device but not a terminal (tty)";
  return std::nullopt;
}

SerialLink::SerialLink(asio::io_context& io, SerialLinkConfig config,
                       std::unique_ptr<Decoder> decoder)
    : io_(io),
      config_(std::move(config)),
      decoder_(std::move(decoder)),
      port_(io),
      reconnect_timer_(io),
      stale_timer_(io),
      read_buffer_(kReadBufferBytes),
      backoff_(config_.reconnect_min) {}

SerialLink::~SerialLink() {
  alive_.reset();
  stop();
}

void SerialLink::start() {
  if (running_) return;
  running_ = true;
  asio::post(io_, [this, alive = std::weak_ptr<int>(alive_)] {
    if (!alive.expired() && running_) try_open();
  });
}

void SerialLink::stop() {
  running_ = false;
  reconnect_timer_.cancel();
  stale_timer_.cancel();
  close_port();
}

void SerialLink::close_port() {
  ++generation_;
  boost::system::error_code ignored;
  port_.close(ignored);
  write_queue_.clear();
  writing_ = false;
}

void SerialLink::try_open() {
  if (auto problem = check_serial_device(config_.device)) {
    ++counters_.open_failures;
    schedule_reconnect(*problem);
    return;
  }
  boost::system::error_code ec;
  port_.open(config_.device, ec);
  if (!ec) port_.set_option(asio::serial_port_base::baud_rate(config_.baud), ec);
  if (!ec) port_.set_option(asio::serial_port_base::character_size(8), ec);
  if (!ec)
    port_.set_option(asio::serial_port_base::parity(asio::serial_port_base::parity::none), ec);
  if (!ec) {
    port_.set_option(asio::serial_port_base::stop_bits(asio::serial_port_base::stop_bits::one), ec);
  }
  if (!ec) {
    port_.set_option(
        asio::serial_port_base::flow_control(asio::serial_port_base::flow_control::none), ec);
  }
  if (ec) {
    ++counters_.open_failures;
    const std::string why =
        config_.device + ": " + ec.message() + " (baud " + std::to_string(config_.baud) + ")";
    close_port();
    schedule_reconnect(why);
    return;
  }
  ++counters_.opens;
  decoder_->resync();  // we join the board's stream wherever it is
  last_frame_time_ = std::chrono::steady_clock::now();
  // Open but no frame yet: stale until the first good frame proves the board is talking.
  set_state(LinkState::kStale, "opened " + config_.device + ", waiting for frames");
  start_read();
  arm_stale_timer();
}

void SerialLink::schedule_reconnect(std::string_view why) {
  set_state(LinkState::kDisconnected, why);
  if (!running_) return;
  reconnect_timer_.expires_after(backoff_);
  backoff_ = std::min(backoff_ * 2, config_.reconnect_max);
  reconnect_timer_.async_wait(
      [this, alive = std::weak_ptr<int>(alive_)](const boost::system::error_code& ec) {
        if (ec || alive.expired() || !running_) return;
        try_open();
      });
}

void SerialLink::start_read() {
  port_.async_read_some(asio::buffer(read_buffer_),
                        [this, alive = std::weak_ptr<int>(alive_), generation = generation_](
                            const boost::system::error_code& ec, std::size_t count) {
                          if (alive.expired() || generation != generation_ || !running_) return;
                          if (ec) {
                            ++counters_.read_errors;
                            const std::string why =
                                config_.device + ": read failed: " + ec.message();
                            close_port();
                            stale_timer_.cancel();
                            backoff_ = config_.reconnect_min;
                            schedule_reconnect(why);
                            return;
                          }
                          const std::span<const std::uint8_t> bytes(read_buffer_.data(), count);
                          if (on_bytes_) on_bytes_(bytes);
                          decoder_->feed(bytes, [this](const BoardFrame& frame) {
                            last_frame_time_ = std::chrono::steady_clock::now();
                            backoff_ = config_.reconnect_min;
                            if (state_ != LinkState::kConnected)
                              set_state(LinkState::kConnected, "frames arriving");
                            if (on_frame_) on_frame_(frame);
                          });
                          // A callback may have stopped the link.
                          if (running_ && generation == generation_) start_read();
                        });
}

bool SerialLink::send(std::vector<std::uint8_t> bytes) {
  if (!port_.is_open()) {
    ++counters_.writes_dropped;
    return false;
  }
  if (write_queue_.size() >= config_.max_queued_writes) {
    // Commands state the wanted state: the oldest queued one is the least useful.
    write_queue_.pop_front();
    ++counters_.writes_dropped;
  }
  write_queue_.push_back(std::move(bytes));
  if (!writing_) start_write();
  return true;
}

void SerialLink::start_write() {
  writing_ = true;
  asio::async_write(port_, asio::buffer(write_queue_.front()),
                    [this, alive = std::weak_ptr<int>(alive_), generation = generation_](
                        const boost::system::error_code& ec, std::size_t) {
                      if (alive.expired() || generation != generation_) return;
                      writing_ = false;
                      if (ec) return;  // the read side notices the failure and reconnects
                      ++counters_.writes;
                      write_queue_.pop_front();
                      if (!write_queue_.empty()) start_write();
                    });
}

void SerialLink::arm_stale_timer() {
  // Check four times per stale period so staleness is reported within 1.25 x stale_after.
  stale_timer_.expires_after(std::max(config_.stale_after / 4, std::chrono::milliseconds(1)));
  stale_timer_.async_wait([this, alive = std::weak_ptr<int>(alive_),
                           generation = generation_](const boost::system::error_code& ec) {
    if (ec || alive.expired() || generation != generation_ || !running_) return;
    const auto silent = std::chrono::steady_clock::now() - last_frame_time_;
    if (state_ == LinkState::kConnected && silent > config_.stale_after) {
      set_state(LinkState::kStale,
                "no good frame for " +
                    std::to_string(
                        std::chrono::duration_cast<std::chrono::milliseconds>(silent).count()) +
                    " ms");
    }
    arm_stale_timer();
  });
}

void SerialLink::set_state(LinkState state, std::string_view why) {
  if (state == state_ && state != LinkState::kDisconnected) return;
  const bool changed = state != state_;
  state_ = state;
  // Repeated failures while disconnected are reported once, not at every retry.
  if (changed && on_state_) on_state_(state, why);
}

}  // namespace firmware_bridge
