// The technician's calibration rig on its own serial line (docs/seat-agent.md "Maintenance rig
// protocol"): one ASCII request line, one answer line. Boost.Asio serial_port, never blocks the
// io_context: the port is opened on the first request (and again after a failure), the answer
// is awaited with a timer.
//
//   seat_agent::RigPort rig(io, "/dev/ttyUSB1", 9600, std::chrono::milliseconds(5000));
//   rig.on_abort([](std::string why) { ... });          // "ABORT <why>": the rig dropped its load
//   rig.send(request, [](bool ok, std::string text) {   // ok: "OK ..." came; else why not
//   });
//
// One request at a time: a new send() replaces the one in flight (whose callback is dropped).
// No answer within the timeout: the callback says "rig not answering on PATH ..." and the port
// is closed, so a late answer cannot be taken for the next request's.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/streambuf.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "maintenance/maintenance.hpp"

namespace seat_agent {

// "LOAD NONE", "LOAD UNIFORM 1.570", "LOAD SENSOR 61 5.000" (without the line end).
std::string rig_request_line(const RigRequest& request);

class RigPort {
 public:
  using Done = std::function<void(bool ok, std::string text)>;
  RigPort(boost::asio::io_context& io, std::string device, std::uint32_t baud,
          std::chrono::milliseconds timeout);
  ~RigPort();
  RigPort(const RigPort&) = delete;
  RigPort& operator=(const RigPort&) = delete;

  void send(const RigRequest& request, Done done);
  void on_abort(std::function<void(std::string)> handler) { on_abort_ = std::move(handler); }
  const std::string& device() const { return device_; }
  bool busy() const { return static_cast<bool>(done_); }

 private:
  void open_port(std::string& why);
  void close_port();
  void read();
  void on_line(std::string line);
  void finish(bool ok, std::string text);

  boost::asio::io_context& io_;
  std::string device_;
  std::uint32_t baud_;
  std::chrono::milliseconds timeout_;
  boost::asio::serial_port port_;
  boost::asio::steady_timer timer_;
  boost::asio::streambuf in_;
  std::string out_;
  std::string request_line_;
  Done done_;
  std::function<void(std::string)> on_abort_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
  std::uint64_t generation_ = 0;  // bumped on close: reads of an old port are ignored
};

}  // namespace seat_agent
