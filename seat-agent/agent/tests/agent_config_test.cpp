// The agent's configuration: defaults need no file; every error names the file, the key and
// what is wrong.
#include "agent/agent_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

namespace {

using seat_agent::AgentConfig;
using seat_agent::ConfigError;
using seat_agent::parse_agent_config;

// The message parse_agent_config throws for text, or "" if it accepts it.
std::string error_of(const std::string& text) {
  try {
    parse_agent_config(text, "seat.json");
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "";
}

std::string validate_error(AgentConfig config) {
  try {
    config.validate("seat.json");
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "";
}

AgentConfig runnable() {
  AgentConfig config;
  config.seat_id = "12C";
  config.device = "/tmp/seat12C";
  return config;
}

TEST(AgentConfig, defaults_need_no_file_and_validate_with_a_seat_and_a_device) {
  const AgentConfig config = runnable();
  EXPECT_NO_THROW(config.validate("command line"));
  EXPECT_EQ(config.rate_hz, 25.0);
  EXPECT_EQ(config.watchdog_ms, 250);
  EXPECT_EQ(config.lockout.initially, seat_agent::InitialLockout::kUnknown);
  EXPECT_EQ(config.control_socket_path(), "/run/seat-agent/12C.sock");
  EXPECT_EQ(config.status_file_path(), "/tmp/seat-agent-12C.status.json");
}

TEST(AgentConfig, an_empty_object_is_the_defaults) {
  const AgentConfig config = parse_agent_config("{}", "seat.json");
  EXPECT_EQ(config.origin, "seat.json");
  EXPECT_EQ(config.stale_after_ms, 200);
}

TEST(AgentConfig, bad_json_says_where) {
  const std::string e = error_of("{\n  \"rate_hz\": 25,\n  oops\n}");
  EXPECT_EQ(e.rfind("seat.json: invalid JSON: parse error at line 3, column", 0), 0u) << e;
}

TEST(AgentConfig, a_number_too_large_for_a_double_is_a_config_error) {
  const std::string e = error_of(R"({"rate_hz": 1e999})");
  EXPECT_EQ(e, "seat.json: invalid JSON: number overflow parsing '1e999'") << e;
}

TEST(AgentConfig, unknown_keys_are_rejected_with_a_suggestion) {
  EXPECT_EQ(error_of(R"({"safety": {"overvoltge_v": 20}})"),
            "seat.json: safety.overvoltge_v: unknown key (did you mean safety.overvoltage_v?)");
  EXPECT_EQ(error_of(R"({"colour": "red"})"), "seat.json: colour: unknown key");
  EXPECT_EQ(error_of(R"({"safety": {"stale_after_ms": 100}})"),
            "seat.json: safety.stale_after_ms: unknown key: set the top-level stale_after_ms");
}

TEST(AgentConfig, out_of_range_values_name_the_key_and_the_limit) {
  EXPECT_EQ(error_of(R"({"safety": {"overvoltage_v": 30}})"),
            "seat.json: safety.overvoltage_v: 30 is above the 24 V maximum");
  EXPECT_EQ(error_of(R"({"rate_hz": 200})"), "seat.json: rate_hz: 200 is above the 112 Hz maximum");
  EXPECT_EQ(error_of(R"({"rate_hz": 2})"), "seat.json: rate_hz: 2 is below the 4 Hz minimum");
  EXPECT_EQ(error_of(R"({"watchdog_ms": 20})"),
            "seat.json: watchdog_ms: 20 is below the 50 ms minimum");
  EXPECT_EQ(error_of(R"({"safety": {"compressor_max_duty": 0}})"),
            "seat.json: safety.compressor_max_duty: 0 must be above 0");
  EXPECT_EQ(error_of(R"({"controller": {"manual_level": 12}})"),
            "seat.json: controller.manual_level: 12 is above controller.manual_levels (10)");
}

TEST(AgentConfig, wrong_types_are_rejected) {
  EXPECT_EQ(error_of(R"({"watchdog_ms": "fast"})"),
            "seat.json: watchdog_ms: expected a number, got \"fast\"");
  EXPECT_EQ(error_of(R"({"watchdog_ms": 250.5})"),
            "seat.json: watchdog_ms: expected a whole number, got 250.5");
  EXPECT_EQ(error_of(R"({"sensing": {"creep": 1}})"),
            "seat.json: sensing.creep: expected true or false, got 1");
  EXPECT_EQ(error_of(R"({"protocol": "v2"})"),
            "seat.json: protocol: \"v2\" is not one of thesis|v1");
  EXPECT_EQ(error_of(R"({"safety": 5})"), "seat.json: safety: expected an object, got 5");
}

TEST(AgentConfig, seat_ids_are_digits_and_an_upper_case_letter_a_to_k) {
  EXPECT_EQ(error_of(R"({"seat_id": "12c"})"),
            "seat.json: seat_id: \"12c\" is not a seat id (1 to 3 digits and a letter A-K in "
            "upper case, e.g. 12C)");
  for (const char* good : {"1A", "12C", "101K"}) EXPECT_TRUE(seat_agent::is_valid_seat_id(good));
  for (const char* bad : {"", "C", "12", "1234A", "12L", "A12", "12CC"}) {
    EXPECT_FALSE(seat_agent::is_valid_seat_id(bad)) << bad;
  }
  AgentConfig config = runnable();
  config.seat_id = "12Z";
  EXPECT_EQ(validate_error(config),
            "seat.json: seat_id: \"12Z\" is not a seat id (1 to 3 digits and a letter A-K in "
            "upper case, e.g. 12C)");
}

TEST(AgentConfig, lockout_source_hub_and_the_cabin_section) {
  const AgentConfig hub = parse_agent_config(
      R"({"lockout": {"source": "hub"}, "cabin": {"domain_id": 7, "dds_profile": "cabin",
          "hub_silence_ms": 2000, "outbox": "/tmp/o-{seat}.json"}})",
      "seat.json");
  EXPECT_EQ(hub.lockout.source, seat_agent::LockoutSource::kHub);
  EXPECT_EQ(hub.cabin.domain_id, 7);
  EXPECT_EQ(hub.cabin.dds_profile, seat_agent::DdsProfile::kCabin);
  EXPECT_EQ(hub.cabin.hub_silence_ms, 2000);
  EXPECT_EQ(error_of(R"({"lockout": {"source": "radio"}})"),
            "seat.json: lockout.source: \"radio\" is not one of local|hub");
  EXPECT_EQ(error_of(R"({"cabin": {"domain_id": 300}})"),
            "seat.json: cabin.domain_id: 300 is above the 232 maximum");
  AgentConfig locked = runnable();
  locked.lockout.source = seat_agent::LockoutSource::kHub;
  locked.lockout.initially = seat_agent::InitialLockout::kUnlocked;
  EXPECT_NE(validate_error(locked).find("lockout.initially: must be \"unknown\""),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"lockout": {"initially": "open"}})"),
            "seat.json: lockout.initially: \"open\" is not one of unknown|locked|unlocked");
}

TEST(AgentConfig, cross_checks_catch_a_line_too_slow_for_the_stale_limit) {
  AgentConfig config = runnable();
  config.protocol = firmware_bridge::Protocol::kThesis;  // 2400 baud: a line every ~2 s
  const std::string e = validate_error(config);
  EXPECT_EQ(e.rfind("seat.json: stale_after_ms: 200 ms is shorter than two frame periods", 0), 0u)
      << e;
  config.baud = 115200;
  EXPECT_EQ(validate_error(config), "");
  AgentConfig v1 = runnable();
  v1.rate_hz = 4;  // 250 ms period
  v1.stale_after_ms = 600;
  EXPECT_EQ(validate_error(v1).rfind("seat.json: watchdog_ms: 250 ms is shorter than two frame", 0),
            0u);
}

TEST(AgentConfig, values_are_read_into_the_sections) {
  const AgentConfig c = parse_agent_config(R"({
    "protocol": "thesis", "baud": 115200, "rate_hz": 20, "stale_after_ms": 300,
    "sensing": {"creep": false},
    "controller": {"mode": "manual", "manual_level": 4, "deadband_kpa": 0.1,
                   "auto_fills_at_full_volts": false},
    "safety": {"overvoltage_v": 22.5},
    "lockout": {"initially": "locked", "reason": "takeoff"},
    "paths": {"status_file": "", "control_socket": "/run/seat/{seat}.sock"},
    "logging": {"level": "debug", "format": "text"}})",
                                           "seat.json");
  EXPECT_EQ(c.protocol, firmware_bridge::Protocol::kThesis);
  EXPECT_EQ(c.effective_baud(), 115200u);
  EXPECT_FALSE(c.sensing.creep.enabled);
  EXPECT_EQ(c.initial_mode, seat_agent::ControlMode::kManual);
  EXPECT_EQ(c.initial_manual_level, 4);
  EXPECT_DOUBLE_EQ(c.controller.deadband_kpa, 0.1);
  EXPECT_FALSE(c.controller.auto_fills_at_full_volts);
  EXPECT_DOUBLE_EQ(c.safety.overvoltage_v, 22.5);
  EXPECT_EQ(c.safety.stale_after_ms, 300);
  EXPECT_EQ(c.lockout.initially, seat_agent::InitialLockout::kLocked);
  EXPECT_EQ(c.lockout.reason, safety::LockoutReason::kTakeoff);
  EXPECT_EQ(c.logging.format, seat_agent::LogFormat::kText);
  AgentConfig named = c;
  named.seat_id = "3A";
  EXPECT_EQ(named.control_socket_path(), "/run/seat/3A.sock");
}

TEST(AgentConfig, missing_mat_file_is_reported_with_its_path) {
  const std::string e = error_of(R"({"mat": "/nonexistent/mat.json"})");
  EXPECT_EQ(e.rfind("seat.json: ", 0), 0u) << e;
  EXPECT_NE(e.find("/nonexistent/mat.json"), std::string::npos) << e;
}

// A new or replaced seat computer has no calibration file yet: the factory default, flagged so
// the agent says so and asks the hub. A file that is there but broken is still an error.
TEST(AgentConfig, an_absent_calibration_file_is_the_factory_default_a_broken_one_an_error) {
  const AgentConfig absent = parse_agent_config(
      R"({"calibration": "/nonexistent/seat12C.calibration.json"})", "seat.json");
  EXPECT_TRUE(absent.calibration_file_absent);
  EXPECT_FALSE(absent.calibration.has_value());
  EXPECT_EQ(absent.calibration_file, "/nonexistent/seat12C.calibration.json");
  EXPECT_FALSE(parse_agent_config("{}", "seat.json").calibration_file_absent);

  const std::string broken = "/tmp/agent-config-test-" + std::to_string(::getpid()) + ".json";
  std::ofstream(broken) << "{\"format\": \"seat-calibration\"";
  const std::string e = error_of(R"({"calibration": ")" + broken + "\"}");
  std::remove(broken.c_str());
  EXPECT_EQ(e.rfind("seat.json: " + broken + ": not valid JSON", 0), 0u) << e;
}

TEST(AgentConfig, the_printed_defaults_load_back_as_the_defaults) {
  const AgentConfig c = parse_agent_config(seat_agent::default_agent_config_json(), "defaults");
  const AgentConfig d;
  EXPECT_EQ(c.rate_hz, d.rate_hz);
  EXPECT_EQ(c.controller.kp_volts_per_kpa, d.controller.kp_volts_per_kpa);
  EXPECT_EQ(c.safety.compressor_rest_ms, d.safety.compressor_rest_ms);
  EXPECT_EQ(c.paths.control_socket, d.paths.control_socket);
}

TEST(AgentConfig, the_example_config_loads_and_validates) {
  AgentConfig c = seat_agent::load_agent_config(SEAT_SOURCE_DIR "/config/seat-agent.example.json");
  EXPECT_NO_THROW(c.validate(c.origin));
  EXPECT_EQ(c.seat_id, "12C");
  EXPECT_EQ(c.unit_serial, "SU-2231-0457");
}

TEST(AgentConfig, a_unit_serial_that_breaks_the_rule_names_the_key_and_why) {
  AgentConfig c = parse_agent_config(R"({"seat_id": "12C", "unit_serial": "su-1"})", "seat.json");
  c.device = "/dev/null";
  try {
    c.validate("seat.json");
    FAIL() << "expected ConfigError";
  } catch (const seat_agent::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "seat.json: unit_serial: must start with an upper-case letter or a digit");
  }
  c.unit_serial = "";  // not named: valid, the hub keeps sets by position only
  EXPECT_NO_THROW(c.validate("seat.json"));
}

TEST(AgentConfig, maintenance_timings_and_the_rig_are_read_and_checked) {
  const AgentConfig c = parse_agent_config(
      R"({"maintenance": {"rig_device": "/dev/ttyUSB1", "rig_timeout_ms": 800,
          "calibration_out": "/var/lib/seat/{seat}.cal.json",
          "zero_check": {"settle_ms": 100, "measure_ms": 300},
          "normalization": {"settle_ms": 200, "load_points_n": [1, 2], "reference": "mat_mean"},
          "preconditioning": {"cycles": 4, "hold_ms": 100},
          "recalibration": {"ramp_loads_n": [0.5, 1, 2, 3, 4]}}})",
      "seat.json");
  EXPECT_EQ(c.maintenance.rig_device, "/dev/ttyUSB1");
  EXPECT_EQ(c.maintenance.rig_timeout_ms, 800);
  EXPECT_EQ(c.maintenance.zero_check.measure_ms, 300);
  EXPECT_EQ(c.maintenance.normalization.load_points_n, (std::vector<double>{1, 2}));
  EXPECT_EQ(c.maintenance.normalization.reference,
            seat_agent::NormalizationOptions::Reference::kMatMean);
  EXPECT_EQ(c.maintenance.preconditioning.cycles, 4);
  EXPECT_EQ(c.maintenance.recalibration.ramp_loads_n.size(), 5U);
  AgentConfig with_seat = c;
  with_seat.seat_id = "12C";
  EXPECT_EQ(with_seat.calibration_out_path(), "/var/lib/seat/12C.cal.json");
  // The defaults are the technician's (docs/sensing.md).
  const AgentConfig d;
  EXPECT_EQ(d.maintenance.normalization.load_points_n, (std::vector<double>{0.5, 1.57, 5.0}));
  EXPECT_TRUE(d.maintenance.rig_device.empty());

  EXPECT_EQ(error_of(R"({"maintenance": {"normalization": {"load_points_n": [1, 0.5]}}})"),
            "seat.json: maintenance.normalization.load_points_n: must be strictly increasing "
            "(0.5 after 1)");
  EXPECT_EQ(error_of(R"({"maintenance": {"zero_check": {"measure_ms": 0}}})"),
            "seat.json: maintenance.zero_check.measure_ms: 0 must be above 0 ms");
  EXPECT_EQ(error_of(R"({"maintenance": {"preconditioning": {"low_n": 9}}})"),
            "seat.json: maintenance.preconditioning.low_n: 9 N must be below "
            "maintenance.preconditioning.high_n (8 N)");
  EXPECT_EQ(error_of(R"({"maintenance": {"recalibration": {"ramp_loads_n": [1, 2]}}})"),
            "seat.json: maintenance.recalibration.ramp_loads_n: needs at least 5 value(s), got 2");
  EXPECT_EQ(error_of(R"({"maintenance": {"normalization": {"load_points_n": [200]}}})"),
            "seat.json: maintenance.normalization.load_points_n: 200 is outside 0.01..98.1 N");
  EXPECT_EQ(error_of(R"({"maintenance": {"rig_devise": "/dev/x"}})"),
            "seat.json: maintenance.rig_devise: unknown key (did you mean "
            "maintenance.rig_device?)");
  AgentConfig same = runnable();
  same.maintenance.rig_device = same.device;
  EXPECT_EQ(validate_error(same),
            "seat.json: maintenance.rig_device: \"/tmp/seat12C\" is the board's device; the rig "
            "has its own serial line");
}

TEST(AgentConfig, every_key_of_the_defaults_is_in_the_reference) {
  const std::string reference = seat_agent::agent_config_reference_markdown();
  const nlohmann::json flat =
      nlohmann::json::parse(seat_agent::default_agent_config_json()).flatten();
  for (const auto& item : flat.items()) {
    // "/maintenance/zero_check/settle_ms" -> "maintenance.zero_check.settle_ms"; arrays end in
    // "/0", "/1"...
    std::string key = item.key().substr(1);
    if (const auto last = key.rfind('/'); std::isdigit(static_cast<unsigned char>(key[last + 1]))) {
      key.resize(last);
    }
    std::replace(key.begin(), key.end(), '/', '.');
    EXPECT_NE(reference.find("| `" + key + "` |"), std::string::npos) << key;
  }
}

// The reference in the docs is the table's own rendering, so it cannot go stale.
TEST(AgentConfig, the_docs_show_the_configuration_reference_of_this_build) {
  const std::string doc_path = SEAT_SOURCE_DIR "/docs/seat-agent.md";
  std::ifstream in(doc_path);
  ASSERT_TRUE(in) << doc_path;
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "<!-- config-reference:begin -->\n";
  const std::string end = "<!-- config-reference:end -->";
  const auto from = doc.find(begin);
  const auto to = doc.find(end);
  ASSERT_NE(from, std::string::npos) << doc_path << " has no " << begin;
  ASSERT_NE(to, std::string::npos) << doc_path << " has no " << end;
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()),
            seat_agent::agent_config_reference_markdown())
      << doc_path << " is stale: put the output of `seat-agent --print-config-reference` between "
      << "its config-reference markers";
}

TEST(AgentConfig, a_missing_file_is_reported) {
  try {
    seat_agent::load_agent_config("/nonexistent/seat.json");
    FAIL();
  } catch (const ConfigError& error) {
    EXPECT_STREQ(error.what(), "/nonexistent/seat.json: cannot open configuration file");
  }
}

}  // namespace
