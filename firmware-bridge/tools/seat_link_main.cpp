// seat-link: the technician's serial tool.
//
//   seat-link dump --device PATH --protocol thesis|v1 [--baud N] [--frames N] [--json]
//   seat-link send --device PATH --protocol thesis|v1 inflate|deflate|close [--hold-s S]
//
// Exit codes: 0 done, 2 device unusable, 3 no valid frame (wrong protocol or baud?), 105-ish from
// CLI11 for bad arguments.
#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/version.hpp"
#include "firmware_bridge/electrical.hpp"
#include "firmware_bridge/serial_link.hpp"
#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace {
namespace asio = boost::asio;
namespace fb = firmware_bridge;
using Clock = std::chrono::steady_clock;

constexpr int kExitDevice = 2;
constexpr int kExitNoFrames = 3;

struct LinkOptions {
  std::string device;
  std::string protocol_name;
  std::uint32_t baud = 0;
  double timeout_s = 10.0;
  fb::Protocol protocol() const { return *fb::parse_protocol(protocol_name); }
};

void add_link_options(CLI::App& command, LinkOptions& options) {
  command.add_option("--device", options.device, "serial device or pseudo-terminal")->required();
  command.add_option("--protocol", options.protocol_name, "thesis or v1")
      ->required()
      ->check(CLI::IsMember({"thesis", "v1"}));
  command.add_option("--baud", options.baud, "line rate (default: thesis 2400, v1 115200)");
  command
      .add_option("--timeout-s", options.timeout_s,
                  "give up when no valid frame arrives within this time")
      ->check(CLI::Range(0.1, 3600.0));
}

nlohmann::json counters_json(const fb::SerialLink& link) {
  const fb::DecoderStats& stats = link.decoder_stats();
  nlohmann::json dropped = nlohmann::json::object();
  for (std::size_t i = 0; i < static_cast<std::size_t>(fb::DropReason::kCount); ++i) {
    dropped[std::string(fb::to_string(static_cast<fb::DropReason>(i)))] = stats.dropped[i];
  }
  return {{"counters",
           {{"bytes", stats.bytes},
            {"frames", stats.frames},
            {"dropped_total", stats.dropped_total()},
            {"dropped", dropped},
            {"lost_frames", stats.lost_frames},
            {"sequence_restarts", stats.sequence_restarts},
            {"link_opens", link.counters().opens},
            {"link_read_errors", link.counters().read_errors}}}};
}

std::string no_frame_message(const LinkOptions& options, const fb::SerialLink& link) {
  const fb::DecoderStats& stats = link.decoder_stats();
  std::ostringstream out;
  if (stats.bytes == 0) {
    out << "no data from " << options.device << " within " << options.timeout_s
        << " s (is the board powered and sending?)";
    return out.str();
  }
  out << "received " << stats.bytes << " bytes from " << options.device << " but no valid "
      << options.protocol_name << " frame within " << options.timeout_s << " s; dropped:";
  for (std::size_t i = 0; i < static_cast<std::size_t>(fb::DropReason::kCount); ++i) {
    if (stats.dropped[i] != 0) {
      out << " " << fb::to_string(static_cast<fb::DropReason>(i)) << "=" << stats.dropped[i];
    }
  }
  out << ". Is --protocol right (thesis|v1), and --baud?";
  return out.str();
}

nlohmann::json frame_json(const fb::BoardFrame& frame, double t_s) {
  nlohmann::json conductance = nlohmann::json::array();
  for (const float g : frame.conductance_us) {
    // JSON has no infinity: null marks a divider at full scale (shorted sensor).
    if (std::isfinite(g)) {
      conductance.push_back(std::round(g * 100.0) / 100.0);
    } else {
      conductance.push_back(nullptr);
    }
  }
  nlohmann::json out = {{"seq", frame.seq},
                        {"t", std::round(t_s * 1e4) / 1e4},
                        {"protocol", fb::to_string(frame.protocol)},
                        {"conductance_us", conductance},
                        {"pressure_adc", std::vector<std::uint16_t>(frame.pressure_adc.begin(),
                                                                    frame.pressure_adc.begin() +
                                                                        frame.pneumatic_channels)}};
  if (frame.board_time_ms) out["board_time_ms"] = *frame.board_time_ms;
  if (frame.fsr_adc) out["fsr_adc"] = *frame.fsr_adc;
  if (frame.supply_adc) out["supply_adc"] = *frame.supply_adc;
  if (frame.status) {
    out["status"] = {{"applied_command_seq", frame.status->applied_command_seq},
                     {"valves", frame.status->valves},
                     {"compressor_volts", frame.status->compressor_volts},
                     {"watchdog_tripped", frame.status->watchdog_tripped},
                     {"never_commanded", frame.status->never_commanded}};
  }
  return out;
}

void print_frame_text(const fb::BoardFrame& frame, double t_s) {
  std::printf("frame %u  t %.3f s", frame.seq, t_s);
  if (frame.board_time_ms) std::printf("  board %u ms", *frame.board_time_ms);
  static constexpr const char* kNames[] = {"cabin", "spring1", "spring2", "inlet"};
  for (std::size_t i = 0; i < frame.pneumatic_channels; ++i) {
    std::printf("  %s %u (%.1f kPa)", kNames[i], frame.pressure_adc[i],
                fb::pressure_kpa_from_adc(frame.pressure_adc[i]));
  }
  if (frame.supply_adc)
    std::printf("  supply %.1f V", fb::supply_volts_from_adc(*frame.supply_adc));
  if (frame.status) {
    std::printf("  valves 0x%02x  compressor %u V%s", frame.status->valves,
                frame.status->compressor_volts, frame.status->watchdog_tripped ? "  WATCHDOG" : "");
  }
  std::printf("\n");
  // Wiring order: 8 sections of 9 FSRs (mat half, 4:1 mux, 9:1 mux), as a technician traces them.
  for (std::size_t section = 0; section < 8; ++section) {
    std::printf("  section %zu (IDs %2zu-%2zu) uS:", section + 1, section * 9 + 1, section * 9 + 9);
    for (std::size_t channel = 0; channel < 9; ++channel) {
      const float g = frame.conductance_us[section * 9 + channel];
      if (std::isfinite(g)) {
        std::printf(" %8.2f", g);
      } else {
        std::printf("  SHORTED");
      }
    }
    std::printf("\n");
  }
}

int run_dump(const LinkOptions& options, std::uint64_t max_frames, bool json) {
  if (auto problem = fb::check_serial_device(options.device)) {
    std::fprintf(stderr, "seat-link: %s\n", problem->c_str());
    return kExitDevice;
  }
  asio::io_context io;
  fb::SerialLink link(io,
                      {.device = options.device,
                       .baud = options.baud ? options.baud : fb::default_baud(options.protocol())},
                      fb::make_decoder(options.protocol()));
  const auto start = Clock::now();
  std::uint64_t printed = 0;
  int exit_code = 0;
  asio::steady_timer timeout(io);
  const auto arm_timeout = [&] {
    timeout.expires_after(std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.timeout_s)));
    timeout.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;
      std::fprintf(stderr, "seat-link: %s\n", no_frame_message(options, link).c_str());
      exit_code = kExitNoFrames;
      io.stop();
    });
  };
  link.on_frame([&](const fb::BoardFrame& frame) {
    const double t_s = std::chrono::duration<double>(Clock::now() - start).count();
    if (json) {
      std::cout << frame_json(frame, t_s).dump() << '\n';
    } else {
      print_frame_text(frame, t_s);
    }
    arm_timeout();  // the timeout is for silence, not for the whole dump
    if (max_frames != 0 && ++printed >= max_frames) io.stop();
  });
  link.on_state([&](fb::LinkState state, std::string_view why) {
    std::fprintf(stderr, "seat-link: link %s: %.*s\n", std::string(fb::to_string(state)).c_str(),
                 static_cast<int>(why.size()), why.data());
  });
  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
  arm_timeout();
  link.start();
  io.run();
  link.stop();
  if (json) {
    std::cout << counters_json(link).dump() << '\n';
  } else {
    std::cout << counters_json(link)["counters"].dump(2) << '\n';
  }
  std::cout.flush();
  return exit_code;
}

int run_send(const LinkOptions& options, const std::string& action_name, int volts, int watchdog_ms,
             double hold_s) {
  if (auto problem = fb::check_serial_device(options.device)) {
    std::fprintf(stderr, "seat-link: %s\n", problem->c_str());
    return kExitDevice;
  }
  const fb::thesis::ValveCommand action = *fb::thesis::parse_valve_command(action_name);
  asio::io_context io;
  fb::SerialLink link(io,
                      {.device = options.device,
                       .baud = options.baud ? options.baud : fb::default_baud(options.protocol())},
                      fb::make_decoder(options.protocol()));
  int exit_code = kExitNoFrames;
  const auto start = Clock::now();
  const auto holding = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count() < hold_s;
  };
  bool sent = false;

  fb::v1::Command command;
  command.seq = static_cast<std::uint16_t>(Clock::now().time_since_epoch().count() & 0xFFFF);
  command.watchdog_ms = static_cast<std::uint16_t>(watchdog_ms);
  switch (action) {
    case fb::thesis::ValveCommand::kClose:
      break;
    case fb::thesis::ValveCommand::kDeflate:
      command.valves = fb::kValveVent1 | fb::kValveVent2;
      break;
    case fb::thesis::ValveCommand::kInflate:
      command.valves = fb::kValveInlet | fb::kValveFill1 | fb::kValveFill2;
      command.compressor_volts = static_cast<std::uint8_t>(volts);
      break;
  }

  // Outlives the callbacks below, which run inside io.run().
  const auto bytes = fb::thesis::encode_command(action);
  if (options.protocol() == fb::Protocol::kThesis) {
    // The sketch reads two bytes right after printing a line: send just after each line end.
    link.on_bytes([&](std::span<const std::uint8_t> chunk) {
      if (std::find(chunk.begin(), chunk.end(), '\n') == chunk.end()) return;
      if (sent && !holding()) return;
      link.send({bytes.begin(), bytes.end()});
      if (!sent) {
        std::printf("seat-link: sent '%s' (\"%c%c\") after a line end\n", action_name.c_str(),
                    bytes[0], bytes[1]);
      }
      sent = true;
      if (!holding()) {
        exit_code = 0;
        // Let the write complete before stopping.
        asio::post(io, [&] { asio::post(io, [&] { io.stop(); }); });
      }
    });
  } else {
    link.on_state([&](fb::LinkState state, std::string_view) {
      if (state != fb::LinkState::kDisconnected && !sent) {
        link.send(fb::v1::encode_command(command));
        sent = true;
      }
    });
    link.on_frame([&](const fb::BoardFrame& frame) {
      if (!frame.status) return;
      if (holding()) {
        link.send(fb::v1::encode_command(command));  // repeat the wanted state every frame
        return;
      }
      if (frame.status->applied_command_seq != command.seq || frame.status->never_commanded) {
        link.send(fb::v1::encode_command(command));
        return;
      }
      std::printf(
          "seat-link: board applied command %u: valves 0x%02x, compressor %u V; it holds this "
          "for %d ms, then its watchdog closes the valves and stops the compressor\n",
          command.seq, frame.status->valves, frame.status->compressor_volts, watchdog_ms);
      exit_code = 0;
      io.stop();
    });
  }

  asio::steady_timer timeout(io);
  timeout.expires_after(std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options.timeout_s + hold_s)));
  timeout.async_wait([&](const boost::system::error_code& ec) {
    if (ec) return;
    std::fprintf(stderr, "seat-link: %s\n",
                 link.decoder_stats().frames == 0
                     ? no_frame_message(options, link).c_str()
                     : "the board did not confirm the command (no frame carried its sequence)");
    io.stop();
  });
  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
  link.start();
  io.run();
  link.stop();
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"seat-link: read and command a seat's boards over its serial line"};
  common::add_version_flag(app, "seat-link");
  app.require_subcommand(1);

  LinkOptions dump_options;
  std::uint64_t frames = 0;
  bool json = false;
  CLI::App* dump = app.add_subcommand("dump", "print decoded frames and the decoder's counters");
  add_link_options(*dump, dump_options);
  dump->add_option("--frames", frames, "stop after this many frames (0: until Ctrl-C)");
  dump->add_flag("--json", json, "one JSON object per frame, then one with the counters");

  LinkOptions send_options;
  std::string action;
  int volts = 10;
  int watchdog_ms = 1000;
  double hold_s = 0.0;
  CLI::App* send = app.add_subcommand("send", "send one valve command");
  add_link_options(*send, send_options);
  send_options.timeout_s = 5.0;
  send->add_option("action", action, "inflate, deflate or close")
      ->required()
      ->check(CLI::IsMember({"inflate", "deflate", "close"}));
  send->add_option("--volts", volts, "v1: compressor volts when inflating")
      ->check(CLI::Range(0, 15));
  send->add_option("--watchdog-ms", watchdog_ms, "v1: the board's watchdog period")
      ->check(CLI::Range(50, 5000));
  send->add_option("--hold-s", hold_s, "repeat the command every frame for this long")
      ->check(CLI::Range(0.0, 3600.0));

  CLI11_PARSE(app, argc, argv);
  try {
    if (dump->parsed()) return run_dump(dump_options, frames, json);
    return run_send(send_options, action, volts, watchdog_ms, hold_s);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seat-link: %s\n", error.what());
    return 1;
  }
}
