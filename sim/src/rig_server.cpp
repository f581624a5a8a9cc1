#include "sim/rig_server.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/numbers.hpp"

namespace sim {

namespace {

std::string format_load(double n) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", n);
  return text;
}

}  // namespace

std::optional<RigCommand> parse_rig_line(std::string_view line, std::string& why) {
  std::istringstream in{std::string(line)};
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  RigCommand c;
  if (words.size() == 1 && words[0] == "PING") return c;
  if (words.empty() || words[0] != "LOAD" || words.size() < 2) {
    why = "bad request: expected PING, LOAD NONE, LOAD UNIFORM <N> or LOAD SENSOR <id> <N>";
    return std::nullopt;
  }
  const std::string& what = words[1];
  if (what == "NONE" && words.size() == 2) {
    c.kind = RigCommand::Kind::kNone;
    return c;
  }
  if (what == "UNIFORM" && words.size() == 3) {
    c.kind = RigCommand::Kind::kUniform;
    if (!common::parse_number(words[2], c.load_n)) {
      why = "bad request: load '" + words[2] + "' is not a number";
      return std::nullopt;
    }
  } else if (what == "SENSOR" && words.size() == 4) {
    c.kind = RigCommand::Kind::kSensor;
    double id = 0;
    if (!common::parse_number(words[2], id) || id != std::floor(id)) {
      why = "bad request: sensor id '" + words[2] + "' is not a whole number";
      return std::nullopt;
    }
    c.sensor_id = static_cast<int>(id);
    if (!common::parse_number(words[3], c.load_n)) {
      why = "bad request: load '" + words[3] + "' is not a number";
      return std::nullopt;
    }
  } else {
    why = "bad request: expected LOAD NONE, LOAD UNIFORM <N> or LOAD SENSOR <id> <N>";
    return std::nullopt;
  }
  if (c.load_n < 0 || c.load_n > RigServer::kMaxLoadN) {
    why = "load " + format_load(c.load_n) + " N is outside the rig's 0..98.1 N";
    return std::nullopt;
  }
  return c;
}

RigServer::RigServer(SeatModel& seat, RigParams params) : seat_(seat), params_(params) {}

std::vector<std::string> RigServer::receive(std::span<const std::uint8_t> bytes) {
  std::vector<std::string> answers;
  for (const std::uint8_t b : bytes) {
    if (b == '\n') {
      if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
      if (discarding_) {
        answers.push_back("ERR bad request: line longer than 128 bytes\n");
      } else if (!buffer_.empty()) {
        std::string answer = request(buffer_);
        if (!answer.empty()) answers.push_back(answer + "\n");
      }
      buffer_.clear();
      discarding_ = false;
    } else if (buffer_.size() >= kMaxLineBytes) {
      discarding_ = true;
    } else {
      buffer_.push_back(static_cast<char>(b));
    }
  }
  return answers;
}

std::string RigServer::request(std::string_view line) {
  std::string why;
  const std::optional<RigCommand> c = parse_rig_line(line, why);
  if (!c) return "ERR " + why;
  if (c->kind == RigCommand::Kind::kPing) return "OK PING";
  const mat::MatSpec& spec = seat_.config().mat;
  std::array<double, 72> target{};
  std::string text = "LOAD NONE";
  if (c->kind != RigCommand::Kind::kNone) {
    // A body on the mat and the rig cannot share it: the rig would press on the passenger.
    if (seat_.passenger()) return "ERR seat occupied: the rig loads only an empty seat";
    if (c->kind == RigCommand::Kind::kUniform) {
      for (std::size_t i = 0; i < spec.sensor_count() && i < target.size(); ++i) {
        target[i] = c->load_n;
      }
      text = "LOAD UNIFORM " + format_load(c->load_n);
    } else {
      if (c->sensor_id < 1 || static_cast<std::size_t>(c->sensor_id) > spec.sensor_count()) {
        return "ERR no sensor " + std::to_string(c->sensor_id) + " on mat " + spec.name;
      }
      target[static_cast<std::size_t>(c->sensor_id - 1)] = c->load_n;
      text = "LOAD SENSOR " + std::to_string(c->sensor_id) + " " + format_load(c->load_n);
    }
  }
  seat_.set_rig_target_n(target, params_.ramp_n_per_s);
  current_ = text;
  loaded_ = c->kind != RigCommand::Kind::kNone && c->load_n > 0;
  // The answer says the load is there: it comes once the actuator has reached it.
  pending_ok_ = "OK " + text;
  return {};
}

std::vector<std::string> RigServer::poll() {
  std::vector<std::string> out;
  if (loaded_ && seat_.passenger()) {
    seat_.set_rig_target_n({}, params_.ramp_n_per_s);
    loaded_ = false;
    current_ = "LOAD NONE";
    if (pending_ok_) {
      out.push_back("ERR seat occupied: the rig loads only an empty seat\n");
      pending_ok_.reset();
    } else {
      out.push_back("ABORT seat occupied: load released\n");
    }
    return out;
  }
  if (pending_ok_ && seat_.rig_at_target()) {
    out.push_back(*pending_ok_ + "\n");
    pending_ok_.reset();
  }
  return out;
}

}  // namespace sim
