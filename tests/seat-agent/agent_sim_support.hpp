// A wire tap for the seat-agent / seat-board-sim tests: a second pseudo-terminal between the two
// processes that forwards every byte both ways and time-stamps what it sees, so a test can tell
// when a frame reached the agent and when the agent's next command reached the board.
//
//   seat-board-sim --pty-link SIM_LINK        (the board's pty)
//   agent_sim::WireTap tap(Protocol::kV1, SIM_LINK, AGENT_LINK);
//   seat-agent --device AGENT_LINK
//   tap.frames(); tap.commands();             // decoded, with steady_clock times
//
// The tap adds no buffering of its own: a byte read on one side is written to the other at once
// (well under a millisecond), then decoded on the side.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/decoder.hpp"
#include "firmware_bridge/electrical.hpp"
#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace agent_sim {

namespace fb = firmware_bridge;
using Clock = std::chrono::steady_clock;

// A frame on its way from the board to the agent, in the agent's own units.
struct TapFrame {
  Clock::time_point t;
  double cabin_kpa = 0;
  std::array<double, 2> gauge_kpa{};  // channel - cabin, as the agent computes it
  std::optional<double> supply_v;     // v1
  std::optional<fb::BoardStatus> status;
};

// A command on its way from the agent to the board. Thesis: "11" inflate is shown as inlet +
// both fills with 15 V (MC2 runs its own level), "01" deflate as both vents, "00" as nothing.
struct TapCommand {
  Clock::time_point t;
  std::uint8_t valves = 0;
  std::uint8_t volts = 0;
  std::optional<std::uint16_t> seq;  // v1
};

inline constexpr std::uint8_t kInlet = fb::kValveInlet;
inline constexpr std::uint8_t kFillBits = fb::kValveInlet | fb::kValveFill1 | fb::kValveFill2;
inline constexpr std::uint8_t kVent1 = fb::kValveVent1;
inline constexpr std::uint8_t kVent2 = fb::kValveVent2;
inline constexpr std::uint8_t kVentBoth = fb::kValveVent1 | fb::kValveVent2;

inline double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

class WireTap {
 public:
  WireTap(fb::Protocol protocol, const std::string& sim_link, const std::string& agent_link)
      : protocol_(protocol), agent_link_(agent_link), decoder_(fb::make_decoder(protocol)) {
    sim_fd_ = ::open(sim_link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (sim_fd_ < 0) throw std::runtime_error("wire tap: cannot open " + sim_link);
    make_raw(sim_fd_);
    master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_fd_ < 0 || ::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0)
      throw std::runtime_error("wire tap: no pseudo-terminal");
    const std::string slave = ::ptsname(master_fd_);
    // Held open for the tap's life: the agent's end never hangs up when it reopens, and the line
    // is raw before the agent first opens it.
    slave_fd_ = ::open(slave.c_str(), O_RDWR | O_NOCTTY);
    if (slave_fd_ < 0) throw std::runtime_error("wire tap: cannot open " + slave);
    make_raw(slave_fd_);
    ::fcntl(master_fd_, F_SETFL, ::fcntl(master_fd_, F_GETFL) | O_NONBLOCK);
    std::remove(agent_link_.c_str());
    if (::symlink(slave.c_str(), agent_link_.c_str()) != 0)
      throw std::runtime_error("wire tap: cannot link " + agent_link_);
    thread_ = std::thread([this] { run(); });
  }
  ~WireTap() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(sim_fd_);
    ::close(slave_fd_);
    ::close(master_fd_);
    std::remove(agent_link_.c_str());
  }
  WireTap(const WireTap&) = delete;
  WireTap& operator=(const WireTap&) = delete;

  std::vector<TapFrame> frames() const {
    std::lock_guard lock(mutex_);
    return frames_;
  }
  std::vector<TapCommand> commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  std::optional<TapFrame> first_frame(const std::function<bool(const TapFrame&)>& pred,
                                      Clock::time_point after = {}) const {
    std::lock_guard lock(mutex_);
    for (const auto& f : frames_)
      if (f.t >= after && pred(f)) return f;
    return std::nullopt;
  }
  std::optional<TapCommand> first_command(const std::function<bool(const TapCommand&)>& pred,
                                          Clock::time_point after = {}) const {
    std::lock_guard lock(mutex_);
    for (const auto& c : commands_)
      if (c.t >= after && pred(c)) return c;
    return std::nullopt;
  }
  std::optional<TapFrame> last_frame() const {
    std::lock_guard lock(mutex_);
    if (frames_.empty()) return std::nullopt;
    return frames_.back();
  }
  std::optional<TapCommand> last_command() const {
    std::lock_guard lock(mutex_);
    if (commands_.empty()) return std::nullopt;
    return commands_.back();
  }

 private:
  static void make_raw(int fd) {
    termios tio{};
    if (::tcgetattr(fd, &tio) != 0) return;
    ::cfmakeraw(&tio);
    ::tcsetattr(fd, TCSANOW, &tio);
  }
  static void write_all(int fd, const std::uint8_t* data, std::size_t n) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(200);
    while (n > 0 && Clock::now() < deadline) {
      const ssize_t w = ::write(fd, data, n);
      if (w > 0) {
        data += w;
        n -= static_cast<std::size_t>(w);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
  }

  void run() {
    std::array<std::uint8_t, 4096> buffer{};
    bool sim_open = true;
    while (!stop_) {
      pollfd fds[2] = {{sim_open ? sim_fd_ : -1, POLLIN, 0}, {master_fd_, POLLIN, 0}};
      if (::poll(fds, 2, 20) <= 0) continue;
      if (sim_open && (fds[0].revents & POLLIN) != 0) {
        const ssize_t n = ::read(sim_fd_, buffer.data(), buffer.size());
        if (n > 0) {
          const auto t = Clock::now();
          write_all(master_fd_, buffer.data(), static_cast<std::size_t>(n));
          on_board_bytes(t, buffer.data(), static_cast<std::size_t>(n));
        }
      } else if (sim_open && (fds[0].revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
        sim_open = false;  // the board was unplugged; the agent's side stays open (stale)
      }
      if ((fds[1].revents & POLLIN) != 0) {
        const ssize_t n = ::read(master_fd_, buffer.data(), buffer.size());
        if (n > 0) {
          const auto t = Clock::now();
          if (sim_open) write_all(sim_fd_, buffer.data(), static_cast<std::size_t>(n));
          on_agent_bytes(t, buffer.data(), static_cast<std::size_t>(n));
        }
      }
    }
  }

  void on_board_bytes(Clock::time_point t, const std::uint8_t* data, std::size_t n) {
    decoder_->feed({data, n}, [&](const fb::BoardFrame& f) {
      TapFrame out;
      out.t = t;
      out.cabin_kpa = fb::pressure_kpa_from_adc(f.pressure_adc[0]);
      for (std::size_t k = 0; k < 2; ++k)
        out.gauge_kpa[k] = fb::pressure_kpa_from_adc(f.pressure_adc[k + 1]) - out.cabin_kpa;
      if (f.supply_adc) out.supply_v = fb::supply_volts_from_adc(*f.supply_adc);
      out.status = f.status;
      std::lock_guard lock(mutex_);
      frames_.push_back(out);
    });
  }

  void on_agent_bytes(Clock::time_point t, const std::uint8_t* data, std::size_t n) {
    if (protocol_ == fb::Protocol::kV1) {
      commands_decoder_.feed({data, n}, [&](const fb::v1::Command& c) {
        std::lock_guard lock(mutex_);
        commands_.push_back({t, c.valves, c.compressor_volts, c.seq});
      });
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      pending_.push_back(data[i]);
      if (pending_.size() < 2) continue;
      const auto command = fb::thesis::interpret_command(pending_[0], pending_[1]);
      pending_.clear();
      TapCommand out{t, 0, 0, std::nullopt};
      if (command == fb::thesis::ValveCommand::kInflate) {
        out.valves = kFillBits;
        out.volts = fb::kMaxCompressorVolts;
      } else if (command == fb::thesis::ValveCommand::kDeflate) {
        out.valves = kVentBoth;
      } else if (!command) {
        out.valves = 0xFF;  // not a command the sketch knows
      }
      std::lock_guard lock(mutex_);
      commands_.push_back(out);
    }
  }

  fb::Protocol protocol_;
  std::string agent_link_;
  int sim_fd_ = -1;
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::unique_ptr<fb::Decoder> decoder_;
  fb::v1::CommandDecoder commands_decoder_;
  std::vector<std::uint8_t> pending_;
  mutable std::mutex mutex_;
  std::vector<TapFrame> frames_;
  std::vector<TapCommand> commands_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace agent_sim
