// seat-agent-ctl: talks to a running seat-agent over its control socket (docs/seat-agent.md).
//
//   seat-agent-ctl [--socket PATH | --seat-id 12C] [--actor WHO] [--timeout-ms N] status [--table]
//   seat-agent-ctl ... lockout on [--reason turbulence] [--seq N] | lockout off | lockout unknown
//   seat-agent-ctl ... mode auto|off|thesis-p | mode manual --level 4 | level 4
//   seat-agent-ctl ... estop | reset | record NAME | record-stop   (NAME in recording.directory)
//   seat-agent-ctl ... maintain zero_check|precondition|normalize|recalibrate
//
// Prints the agent's JSON response (status --table: a short table). Every request carries
// "deadline_ms" (now + --timeout-ms): the agent does not act on one this call stopped waiting for.
// Exit codes: 0 ok, 1 the agent refused (its "error" is printed; "forbidden" with what level is
// needed), 2 no agent on the socket or no answer.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/local_control.hpp"
#include "common/version.hpp"

namespace {

constexpr int kExitRefused = 1;
constexpr int kExitNoAgent = 2;
constexpr int kDefaultTimeoutMs = 5000;

struct Failure {
  std::string what;
};

// One request line out, one response line back.
std::string round_trip(const std::string& path, const std::string& request, int timeout_ms) {
  if (::access(path.c_str(), F_OK) != 0) {
    throw Failure{"no control socket at " + path +
                  " (is seat-agent running for this seat? see --socket / --seat-id)"};
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0) throw Failure{std::string("socket: ") + std::strerror(errno)};
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof address.sun_path) {
    ::close(fd);
    throw Failure{path + ": path too long for a Unix socket"};
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int err = errno;
    ::close(fd);
    throw Failure{path + ": cannot connect: " + std::strerror(err) +
                  (err == ECONNREFUSED ? " (a socket file left behind by a stopped agent?)" : "")};
  }
  const std::string line = request + "\n";
  for (std::size_t sent = 0; sent < line.size();) {
    const ssize_t n = ::send(fd, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      ::close(fd);
      throw Failure{path + ": send failed: " + std::strerror(errno)};
    }
    sent += static_cast<std::size_t>(n);
  }
  std::string reply;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  char buffer[4096];
  while (reply.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    pollfd pfd{fd, POLLIN, 0};
    if (left <= 0 || ::poll(&pfd, 1, static_cast<int>(left)) <= 0) {
      ::close(fd);
      throw Failure{path + ": no answer within " + std::to_string(timeout_ms) + " ms"};
    }
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) {
      ::close(fd);
      throw Failure{path + ": the agent closed the connection without answering"};
    }
    reply.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return reply.substr(0, reply.find('\n'));
}

void print_table(const nlohmann::json& s) {
  const auto get = [&](const char* a, const char* b) { return s.at(a).at(b).dump(); };
  std::printf("seat        %s (%s)\n", s.at("seat").get<std::string>().c_str(),
              s.at("protocol").get<std::string>().c_str());
  std::printf("link        %s  frames %s  dropped %s\n",
              s.at("link").at("state").get<std::string>().c_str(),
              get("frames", "processed").c_str(), get("decoder", "dropped_total").c_str());
  std::printf("safety      %s  faults [%s]\n",
              s.at("safety").at("state").get<std::string>().c_str(),
              s.at("safety").at("faults").get<std::string>().c_str());
  std::printf("lockout     known %s  active %s  reason %s  acked %s  compliant %s\n",
              get("lockout", "known").c_str(), get("lockout", "active").c_str(),
              s.at("lockout").at("reason").get<std::string>().c_str(),
              get("lockout", "acked_seq").c_str(), get("lockout", "compliant").c_str());
  std::printf("control     %s  level %s  phase %s  setpoint %s kPa\n",
              s.at("control").at("mode").get<std::string>().c_str(),
              get("control", "manual_level").c_str(),
              s.at("control").at("phase").get<std::string>().c_str(),
              get("control", "setpoint_kpa").c_str());
  std::printf("pneumatics  cabin %s kPa  gauge %s kPa  supply %s V\n",
              get("pneumatics", "cabin_kpa").c_str(), get("pneumatics", "gauge_kpa").c_str(),
              get("pneumatics", "supply_v").c_str());
  std::printf("command     valves %s  compressor %s V\n", get("command", "valves").c_str(),
              get("command", "compressor_volts").c_str());
  std::printf("metrics     BRD %s %%  peak %s kPa  contact %s m^2\n",
              get("metrics", "brd_percent").c_str(), get("metrics", "peak_kpa").c_str(),
              get("metrics", "contact_area_m2").c_str());
}

// What the command line asked for, filled by CLI11.
struct Options {
  std::string socket_path, seat_id;
  std::string actor;
  int timeout_ms = kDefaultTimeoutMs;
  bool table = false;
  std::string lockout_state, reason = "crew";
  std::optional<std::uint32_t> seq;
  std::string mode;
  std::optional<int> mode_level;
  int level = 0;
  std::string record_path;
  std::string procedure;
};

struct Subcommands {
  CLI::App *status, *lockout, *mode, *level, *estop, *reset, *record, *record_stop, *maintain;
};

Subcommands add_subcommands(CLI::App& app, Options& o) {
  Subcommands c{};
  c.status = app.add_subcommand("status", "print the agent's status");
  c.status->add_flag("--table", o.table, "a short table instead of JSON");

  c.lockout = app.add_subcommand("lockout", "set the local lockout");
  c.lockout->add_option("state", o.lockout_state, "on, off or unknown")
      ->required()
      ->check(CLI::IsMember({"on", "off", "unknown"}));
  c.lockout->add_option("--reason", o.reason,
                        "taxi, takeoff, landing, turbulence, emergency, crew");
  c.lockout->add_option("--seq", o.seq, "lockout sequence number (default: the agent counts)");

  c.mode = app.add_subcommand("mode", "set the control mode");
  c.mode->add_option("mode", o.mode, "off, auto, manual or thesis-p")
      ->required()
      ->check(CLI::IsMember({"off", "auto", "manual", "thesis-p"}));
  c.mode->add_option("--level", o.mode_level, "manual lumbar level (0..10 by default)");

  c.level = app.add_subcommand("level", "manual mode at this lumbar level");
  c.level->add_option("level", o.level, "0..10 by default")->required();

  c.estop = app.add_subcommand("estop", "emergency stop (vent, latched until reset)");
  c.reset = app.add_subcommand("reset", "clear latched faults whose cause has gone");
  c.record = app.add_subcommand("record", "record raw frames and pressures (JSON Lines)");
  c.record
      ->add_option("name", o.record_path,
                   "a new file in the agent's recording.directory (a file name, or a path "
                   "directly inside it)")
      ->required();
  c.record_stop = app.add_subcommand("record-stop", "stop recording");
  c.maintain = app.add_subcommand(
      "maintain", "start a maintenance procedure (its record: status.maintenance, the log)");
  c.maintain
      ->add_option("procedure", o.procedure, "zero_check, precondition, normalize or recalibrate")
      ->required()
      ->check(CLI::IsMember({"zero_check", "precondition", "normalize", "recalibrate"}));
  return c;
}

// The request line for the subcommand given.
nlohmann::json make_request(const Subcommands& c, const Options& o) {
  nlohmann::json request;
  if (c.status->parsed()) {
    request = {{"cmd", "status"}};
  } else if (c.lockout->parsed()) {
    if (o.lockout_state == "unknown") {
      request = {{"cmd", "lockout-unknown"}};
    } else {
      request = {{"cmd", "lockout"}, {"active", o.lockout_state == "on"}, {"reason", o.reason}};
      if (o.seq) request["seq"] = *o.seq;
    }
  } else if (c.mode->parsed()) {
    request = {{"cmd", "mode"}, {"mode", o.mode}};
    if (o.mode_level) request["level"] = *o.mode_level;
  } else if (c.level->parsed()) {
    request = {{"cmd", "level"}, {"level", o.level}};
  } else if (c.estop->parsed()) {
    request = {{"cmd", "estop"}};
  } else if (c.reset->parsed()) {
    request = {{"cmd", "reset"}};
  } else if (c.record->parsed()) {
    request = {{"cmd", "record"}, {"path", o.record_path}};
  } else if (c.record_stop->parsed()) {
    request = {{"cmd", "record-stop"}};
  } else if (c.maintain->parsed()) {
    request = {{"cmd", "maintain"}, {"kind", o.procedure}};
  }
  return request;
}

// Sends the request, prints the answer; returns the exit code.
int ask_agent(const Options& o, nlohmann::json request) {
  const std::string& socket_path = o.socket_path;
  if (!o.actor.empty()) request["actor"] = o.actor;
  common::set_deadline(request, o.timeout_ms);
  try {
    const std::string reply_text = round_trip(socket_path, request.dump(), o.timeout_ms);
    nlohmann::json reply;
    try {
      reply = nlohmann::json::parse(reply_text);
    } catch (const nlohmann::json::exception&) {  // parse_error, out_of_range (1e999)
      std::fprintf(stderr, "seat-agent-ctl: the agent answered something that is not JSON: %s\n",
                   reply_text.c_str());
      return kExitNoAgent;
    }
    const bool ok = reply.value("ok", false);
    if (!ok) {
      const std::string error = reply.value("error", std::string("(no reason given)"));
      const std::string message = reply.value("message", std::string());
      std::fprintf(stderr, "seat-agent-ctl: refused: %s%s\n", error.c_str(),
                   message.empty() ? "" : (": " + message).c_str());
      return error == "deadline_exceeded" ? kExitNoAgent : kExitRefused;
    }
    if (o.table && reply.contains("status")) {
      print_table(reply["status"]);
    } else {
      std::cout << reply.dump() << '\n';
    }
    return 0;
  } catch (const Failure& failure) {
    std::fprintf(stderr, "seat-agent-ctl: %s\n", failure.what.c_str());
    return kExitNoAgent;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seat-agent-ctl: %s\n", error.what());
    return kExitNoAgent;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"seat-agent-ctl: control and status of a running seat-agent"};
  common::add_version_flag(app, "seat-agent-ctl");
  app.require_subcommand(1);
  Options o;
  app.add_option("--socket", o.socket_path, "the agent's control socket");
  app.add_option("--seat-id", o.seat_id, "use the default socket /run/seat-agent/<seat>.sock");
  app.add_option("--actor", o.actor, "who asks, for the agent's log (e.g. tech:J.Doe)");
  app.add_option("--timeout-ms", o.timeout_ms, "how long to wait for the answer (its deadline)")
      ->check(CLI::Range(1, 600'000));
  const Subcommands subcommands = add_subcommands(app, o);
  CLI11_PARSE(app, argc, argv);

  if (o.socket_path.empty()) {
    if (o.seat_id.empty()) {
      std::fprintf(stderr, "seat-agent-ctl: give --socket PATH or --seat-id SEAT\n");
      return kExitNoAgent;
    }
    o.socket_path = "/run/seat-agent/" + o.seat_id + ".sock";
  }
  return ask_agent(o, make_request(subcommands, o));
}
