// The parameter table: one row per key drives reading, checks, the defaults document and the
// reference; both wordings keep the messages their configurations had.
#include "common/config_table.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace {

using nlohmann::json;

enum class Colour : std::uint8_t { kRed, kGreen };

struct Limits {
  double volts = 12.0;
  std::int64_t window_ms = 500;
};

struct Demo {
  std::string name;
  Colour colour = Colour::kRed;
  bool enabled = true;
  std::string socket = "/tmp/demo.sock";
  Limits limits;
  std::vector<double> loads_n{0.5, 1.0};
  std::vector<std::string> days{"mon"};
};

using Table = common::ConfigTable<Demo>;

Table make_table(common::Wording wording) {
  return Table(
      {Table::text("name", &Demo::name, "who").example("alice"),
       Table::choice("colour", &Demo::colour, {{"red", Colour::kRed}, {"green", Colour::kGreen}},
                     "what colour"),
       Table::boolean("enabled", &Demo::enabled, "on | off"),
       Table::path("socket", &Demo::socket, "where"),
       Table::number("limits.volts", common::at(&Demo::limits, &Limits::volts),
                     common::left_open(0, 24), "V", "supply limit"),
       Table::number("limits.window_ms", common::at(&Demo::limits, &Limits::window_ms),
                     common::closed(100, 86'400'000), "ms", "window"),
       Table::increasing_numbers("loads_n", &Demo::loads_n, common::closed(0.01, 98.1), "N", 2,
                                 "loads"),
       Table::word_list(
           "days", {"mon", "tue"}, "day name", "days", [](const Demo& d) { return json(d.days); },
           [](Demo& d, const json& v) { d.days = v.get<std::vector<std::string>>(); })},
      wording, {{"limits.amps", "set limits.volts"}});
}

std::string error_of(const Table& table, const std::string& text) {
  Demo demo;
  try {
    table.read(json::parse(text), demo);
  } catch (const common::ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTable, ReadsNestedKeysIntoTheStruct) {
  const Table table = make_table(common::Wording::kSentences);
  Demo demo;
  table.read(json::parse(R"({"colour": "green", "limits": {"volts": 5, "window_ms": 200.0},
                             "loads_n": [1, 2, 3], "days": ["tue"]})"),
             demo);
  EXPECT_EQ(demo.colour, Colour::kGreen);
  EXPECT_EQ(demo.limits.volts, 5.0);
  EXPECT_EQ(demo.limits.window_ms, 200);
  EXPECT_EQ(demo.loads_n, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(demo.days, (std::vector<std::string>{"tue"}));
  EXPECT_EQ(demo.socket, "/tmp/demo.sock");  // absent: the default stays
}

TEST(ConfigTable, SentencesNameTheLimitAndSuggestNearMisses) {
  const Table table = make_table(common::Wording::kSentences);
  EXPECT_EQ(error_of(table, R"({"limits": {"volts": 30}})"),
            "limits.volts: 30 is above the 24 V maximum");
  EXPECT_EQ(error_of(table, R"({"limits": {"volts": 0}})"), "limits.volts: 0 must be above 0 V");
  EXPECT_EQ(error_of(table, R"({"limits": {"window_ms": 250.5}})"),
            "limits.window_ms: expected a whole number, got 250.5");
  EXPECT_EQ(error_of(table, R"({"colour": "blue"})"), "colour: \"blue\" is not one of red|green");
  EXPECT_EQ(error_of(table, R"({"limits": {"volt": 5}})"),
            "limits.volt: unknown key (did you mean limits.volts?)");
  EXPECT_EQ(error_of(table, R"({"limits": {"amps": 5}})"),
            "limits.amps: unknown key: set limits.volts");
  EXPECT_EQ(error_of(table, R"({"loads_n": [2, 1]})"),
            "loads_n: must be strictly increasing (1 after 2)");
  EXPECT_EQ(error_of(table, R"({"loads_n": [2]})"), "loads_n: needs at least 2 value(s), got 1");
  EXPECT_EQ(error_of(table, R"({"days": ["mon", "sun"]})"),
            "days[1]: \"sun\" is not one of mon|tue");
  EXPECT_EQ(error_of(table, R"({"limits": 5})"), "limits: expected an object, got 5");
  EXPECT_EQ(error_of(table, "[]"), "(top level): expected an object, got []");
}

TEST(ConfigTable, IntervalsGiveTheIntervalAndListTheAllowedKeys) {
  const Table table = make_table(common::Wording::kIntervals);
  EXPECT_EQ(error_of(table, R"({"limits": {"window_ms": 3000.0}})"),
            "limits.window_ms: expected an integer in [100, 86400000], got 3000.0");
  EXPECT_EQ(error_of(table, R"({"limits": {"volts": "high"}})"),
            "limits.volts: expected a number in (0, 24], got \"high\"");
  EXPECT_EQ(error_of(table, R"({"colour": "blue"})"),
            "colour: expected one of red, green, got \"blue\"");
  EXPECT_EQ(error_of(table, R"({"days": ["sun"]})"),
            "days[0]: expected a day name (mon, tue), got \"sun\"");
  // Unknown keys are refused before values are read.
  EXPECT_EQ(error_of(table, R"({"limits": {"volts": 30, "volt": 5}})"),
            "limits.volt: unknown key (allowed here: volts, window_ms)");
  EXPECT_EQ(error_of(table, "[]"), "the file: expected an object");
}

TEST(ConfigTable, ChecksValuesSetInCodeWithTheSameWords) {
  const Table table = make_table(common::Wording::kSentences);
  Demo demo;
  EXPECT_NO_THROW(table.check(demo));
  demo.limits.volts = 200;
  try {
    table.check(demo);
    FAIL();
  } catch (const common::ParameterError& e) {
    EXPECT_EQ(e.path(), "limits.volts");
    EXPECT_EQ(e.problem(), "200 is above the 24 V maximum");
  }
}

TEST(ConfigTable, TheDefaultsDocumentHasEveryKeyInTableOrder) {
  EXPECT_EQ(make_table(common::Wording::kSentences).defaults_json(),
            R"({
  "name": "alice",
  "colour": "red",
  "enabled": true,
  "socket": "/tmp/demo.sock",
  "limits": {
    "volts": 12.0,
    "window_ms": 500
  },
  "loads_n": [
    0.5,
    1.0
  ],
  "days": [
    "mon"
  ]
}
)");
}

TEST(ConfigTable, TheReferenceIsAMarkdownTable) {
  const std::string md = make_table(common::Wording::kSentences).reference_markdown();
  EXPECT_EQ(
      md.rfind("| key | default | range | unit | meaning |\n| --- | --- | --- | --- | --- |\n", 0),
      0u)
      << md;
  EXPECT_NE(md.find("| `name` | (none; e.g. `alice`) | text |  | who |\n"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| `enabled` | `true` | `true`, `false` |  | on \\| off |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `limits.volts` | 12 | (0, 24] | V | supply limit |\n"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| `limits.window_ms` | 500 | [100, 86400000], integer | ms | window |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `colour` | `red` | `red`, `green` |  | what colour |\n"), std::string::npos)
      << md;
  EXPECT_NE(
      md.find("| `loads_n` | [0.5, 1] | each in [0.01, 98.1], increasing, at least 2 values |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| `days` | `mon` | any of `mon`, `tue` |  | days |\n"), std::string::npos)
      << md;
}

}  // namespace

namespace {

struct Access {
  std::vector<std::string> groups;
};

TEST(ConfigTable, ANamesKeyTakesAListOfNamesWithoutSpaces) {
  using AccessTable = common::ConfigTable<Access>;
  const AccessTable table(
      {AccessTable::names("control.groups", &Access::groups, "group name", "who may")},
      common::Wording::kIntervals);
  Access access;
  table.read(json::parse(R"({"control": {"groups": ["cabin-crew", "tech"]}})"), access);
  EXPECT_EQ(access.groups, (std::vector<std::string>{"cabin-crew", "tech"}));
  for (const char* bad :
       {R"({"control": {"groups": "cabin-crew"}})", R"({"control": {"groups": ["cabin crew"]}})",
        R"({"control": {"groups": [""]}})", R"({"control": {"groups": [7]}})"}) {
    Access a;
    EXPECT_THROW(table.read(json::parse(bad), a), common::ParameterError) << bad;
  }
  EXPECT_NE(table.reference_markdown().find("| `control.groups` | (none) | list of group names |"),
            std::string::npos)
      << table.reference_markdown();
}

}  // namespace
