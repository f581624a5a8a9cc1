#include "agent_runtime/rig_port.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/write.hpp>
#include <cstdio>

namespace seat_agent {
namespace asio = boost::asio;

namespace {
// An answer line longer than this is not one of the protocol's.
constexpr std::size_t kMaxAnswerBytes = 512;
}  // namespace

std::string rig_request_line(const RigRequest& request) {
  char text[64];
  switch (request.mode) {
    case RigRequest::Mode::kNone:
      return "LOAD NONE";
    case RigRequest::Mode::kUniform:
      std::snprintf(text, sizeof text, "LOAD UNIFORM %.3f", request.load_n);
      return text;
    case RigRequest::Mode::kSensor:
      std::snprintf(text, sizeof text, "LOAD SENSOR %d %.3f", request.sensor_id, request.load_n);
      return text;
  }
  return "LOAD NONE";
}

RigPort::RigPort(asio::io_context& io, std::string device, std::uint32_t baud,
                 std::chrono::milliseconds timeout)
    : io_(io),
      device_(std::move(device)),
      baud_(baud),
      timeout_(timeout),
      port_(io),
      timer_(io),
      in_(kMaxAnswerBytes) {}

RigPort::~RigPort() {
  *alive_ = false;
  done_ = nullptr;
  close_port();
  timer_.cancel();
}

void RigPort::open_port(std::string& why) {
  boost::system::error_code ec;
  port_.open(device_, ec);
  if (!ec) port_.set_option(asio::serial_port_base::baud_rate(baud_), ec);
  if (!ec) port_.set_option(asio::serial_port_base::character_size(8), ec);
  if (!ec) {
    port_.set_option(asio::serial_port_base::parity(asio::serial_port_base::parity::none), ec);
  }
  if (!ec) {
    port_.set_option(asio::serial_port_base::stop_bits(asio::serial_port_base::stop_bits::one), ec);
  }
  if (ec) {
    why = ec.message();
    close_port();
    return;
  }
  in_.consume(in_.size());
  read();
}

void RigPort::close_port() {
  ++generation_;
  boost::system::error_code ignored;
  if (port_.is_open()) port_.close(ignored);
}

void RigPort::send(const RigRequest& request, Done done) {
  done_ = std::move(done);
  request_line_ = rig_request_line(request);
  if (!port_.is_open()) {
    std::string why;
    open_port(why);
    if (!port_.is_open()) {
      // Answered from the io_context, never from inside send().
      asio::post(io_, [done = std::move(done_),
                       text = "rig not answering on " + device_ + ": cannot open it: " + why]() {
        done(false, text);
      });
      done_ = nullptr;
      return;
    }
  }
  out_ = request_line_ + "\n";
  std::weak_ptr<bool> token = alive_;
  const std::uint64_t generation = generation_;
  asio::async_write(port_, asio::buffer(out_),
                    [this, token, generation](const boost::system::error_code& ec, std::size_t) {
                      auto alive = token.lock();
                      if (!alive || !*alive || generation != generation_ || !ec) return;
                      close_port();
                      finish(false,
                             "rig not answering on " + device_ + ": write failed: " + ec.message());
                    });
  timer_.expires_after(timeout_);
  timer_.async_wait([this, token, line = request_line_](const boost::system::error_code& ec) {
    auto alive = token.lock();
    if (ec || !alive || !*alive || !done_ || line != request_line_) return;
    close_port();  // a late answer must not be taken for the next request's
    finish(false, "rig not answering on " + device_ + " (no answer to '" + line + "' within " +
                      std::to_string(timeout_.count()) + " ms)");
  });
}

void RigPort::read() {
  std::weak_ptr<bool> token = alive_;
  const std::uint64_t generation = generation_;
  asio::async_read_until(
      port_, in_, '\n',
      [this, token, generation](const boost::system::error_code& ec, std::size_t n) {
        auto alive = token.lock();
        if (!alive || !*alive || generation != generation_) return;
        if (ec == asio::error::not_found) {  // no line end within the limit: garbage
          in_.consume(in_.size());
          read();
          return;
        }
        if (ec) {
          close_port();
          if (done_)
            finish(false, "rig not answering on " + device_ + ": read failed: " + ec.message());
          return;
        }
        std::string line(asio::buffers_begin(in_.data()),
                         asio::buffers_begin(in_.data()) + static_cast<std::ptrdiff_t>(n));
        in_.consume(n);
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
        on_line(std::move(line));
        if (generation == generation_) read();
      });
}

void RigPort::on_line(std::string line) {
  if (line.empty()) return;
  if (line.rfind("ABORT", 0) == 0) {
    const std::string why = line.size() > 6 ? line.substr(6) : "no reason given";
    if (on_abort_) on_abort_("the rig dropped its load: " + why);
    return;
  }
  if (!done_) return;  // nobody asked: a stray answer
  if (line.rfind("OK", 0) == 0) {
    finish(true, line);
  } else if (line.rfind("ERR", 0) == 0) {
    finish(false, "the rig refused '" + request_line_ +
                      "': " + (line.size() > 4 ? line.substr(4) : std::string("no reason given")));
  } else {
    finish(false, "the rig answered '" + line.substr(0, 80) + "' to '" + request_line_ +
                      "' (expected OK or ERR)");
  }
}

void RigPort::finish(bool ok, std::string text) {
  timer_.cancel();
  Done done = std::move(done_);
  done_ = nullptr;
  if (done) done(ok, std::move(text));
}

}  // namespace seat_agent
