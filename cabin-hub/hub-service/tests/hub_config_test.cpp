// The hub's JSON configuration: defaults, the example file, and errors that name the key.
#include "hub_service/hub_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace {

using cabin_hub::HubConfigError;
using cabin_hub::parse_hub_config;

std::string error_of(const std::string& text) {
  try {
    (void)parse_hub_config(text, "hub.json");
  } catch (const HubConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(HubConfig, AnEmptyObjectGivesTheDefaults) {
  const cabin_hub::HubConfig c = parse_hub_config("{}");
  EXPECT_DOUBLE_EQ(c.depressurization.level_limit_ft, 10'000.0);
  EXPECT_EQ(c.compliance.silent_after_ms, 3000);
  EXPECT_TRUE(c.phases.phase_lockout[1]);  // taxi_out
  EXPECT_EQ(c.dds_profile, "loopback");
}

TEST(HubConfig, TheExampleFileLoads) {
  const cabin_hub::HubConfig c = cabin_hub::load_hub_config(CABIN_HUB_EXAMPLE_CONFIG);
  EXPECT_EQ(c.dds_profile, "cabin");
  EXPECT_EQ(c.control_socket, "/run/cabin/cabin-hub.sock");
  EXPECT_EQ(c.pressure.drift_duration_ms, 30'000);
}

TEST(HubConfig, TheLevelLimitMayBeGivenInKpa) {
  const cabin_hub::HubConfig c =
      parse_hub_config(R"({"depressurization": {"level_limit_kpa": 69.68}})");
  EXPECT_NEAR(c.depressurization.level_limit_ft, 10'000.0, 10.0);
  EXPECT_NE(error_of(R"({"depressurization": {"level_limit_kpa": 69.7, "level_limit_ft": 9000}})"),
            "");
}

TEST(HubConfig, AnUnknownKeyIsAnErrorNamingIt) {
  const std::string e = error_of(R"({"depressurization": {"level_limt_ft": 9000}})");
  EXPECT_NE(e.find("hub.json: depressurization.level_limt_ft: unknown key"), std::string::npos)
      << e;
  EXPECT_NE(error_of(R"({"silence": 3})").find("silence: unknown key"), std::string::npos);
}

TEST(HubConfig, WrongTypesAndRangesAreErrorsNamingTheKey) {
  EXPECT_NE(error_of(R"({"silence_timeout_ms": "3s"})")
                .find("silence_timeout_ms: expected an "
                      "integer"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"pressure": {"min_seats": 0}})").find("pressure.min_seats"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"lockout_phases": ["taxi_out", "hover"]})").find("lockout_phases[1]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"dds": {"profile": "wifi"}})").find("dds.profile: expected one of"),
            std::string::npos);
  EXPECT_NE(error_of("{not json").find("not valid JSON"), std::string::npos);
}

TEST(HubConfig, ANumberTooLargeForADoubleIsAConfigError) {
  EXPECT_THROW(parse_hub_config(R"({"state_period_ms": 1e999})", "hub.json"), HubConfigError);
  EXPECT_THROW(parse_hub_config("-1e999", "hub.json"), HubConfigError);
}

TEST(HubConfig, LockoutPhasesReplaceTheDefaultSet) {
  const cabin_hub::HubConfig c = parse_hub_config(R"({"lockout_phases": ["takeoff"]})");
  EXPECT_FALSE(c.phases.phase_lockout[1]);  // taxi_out no longer locks
  EXPECT_TRUE(c.phases.phase_lockout[2]);
}

TEST(HubConfig, ThePrintedDefaultsLoadBackAsTheDefaults) {
  const cabin_hub::HubConfig c = parse_hub_config(cabin_hub::default_hub_config_json());
  const cabin_hub::HubConfig d;
  EXPECT_DOUBLE_EQ(c.depressurization.level_limit_ft, d.depressurization.level_limit_ft);
  EXPECT_EQ(c.phases.phase_lockout, d.phases.phase_lockout);
  EXPECT_EQ(c.pressure.min_seats, d.pressure.min_seats);
  EXPECT_EQ(c.retry_max_ms, d.retry_max_ms);
  EXPECT_EQ(c.dds_profile, d.dds_profile);
  EXPECT_EQ(c.control_socket, d.control_socket);
}

// The keys of a JSON document, without array indices ("/lockout_phases/0" -> "/lockout_phases").
std::set<std::string> keys_of(const nlohmann::json& doc) {
  std::set<std::string> keys;
  for (const auto& item : doc.items()) {
    std::string key = item.key();
    if (const auto last = key.rfind('/');
        key.find_first_not_of("0123456789", last + 1) == std::string::npos) {
      key.resize(last);
    }
    keys.insert(key);
  }
  return keys;
}

TEST(HubConfig, TheExampleFileHasEveryKeyOfTheDefaults) {
  std::ifstream in(CABIN_HUB_EXAMPLE_CONFIG);
  const nlohmann::json example = nlohmann::json::parse(in).flatten();
  const nlohmann::json defaults =
      nlohmann::json::parse(cabin_hub::default_hub_config_json()).flatten();
  EXPECT_EQ(keys_of(example), keys_of(defaults));
}

// The reference in the docs is the table's own rendering, so it cannot go stale.
TEST(HubConfig, TheDocsShowTheConfigurationReferenceOfThisBuild) {
  std::ifstream in(CABIN_HUB_DOC);
  ASSERT_TRUE(in) << CABIN_HUB_DOC;
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "<!-- config-reference:begin -->\n";
  const std::string end = "<!-- config-reference:end -->";
  const auto from = doc.find(begin);
  const auto to = doc.find(end);
  ASSERT_NE(from, std::string::npos) << CABIN_HUB_DOC << " has no " << begin;
  ASSERT_NE(to, std::string::npos) << CABIN_HUB_DOC << " has no " << end;
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()),
            cabin_hub::hub_config_reference_markdown())
      << CABIN_HUB_DOC << " is stale: put the output of `cabin-hub --print-config-reference` "
      << "between its config-reference markers";
}

}  // namespace
