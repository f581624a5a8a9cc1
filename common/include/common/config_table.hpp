// A configuration's keys declared once, as a table of rows: the key's dotted JSON path, where its
// value lives in the configuration struct (its default is that struct's), its kind, range, unit and
// one-line meaning. The table then reads a JSON document into the struct (types, ranges, unknown
// keys, every message naming the key), re-checks a struct filled in code, writes the defaults as a
// JSON document and renders the Markdown reference for the docs. Checks between keys stay with
// each configuration, after the table.
//
//   using Table = common::ConfigTable<HubConfig>;
//   const Table table(
//       {Table::number("state_period_ms", &HubConfig::state_period_ms, common::closed(100, 60'000),
//                      "ms", "CabinState refresh period"),
//        Table::string_choice("dds.profile", &HubConfig::dds_profile, {"loopback", "cabin"},
//                             "participant profile")},
//       common::Wording::kIntervals);
//   table.read(document, config);  // throws common::ParameterError: path() and problem()
//   table.check(config);           // the same checks on values set in code
//   std::cout << table.defaults_json() << table.reference_markdown();
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace common {

enum class Kind : std::uint8_t {
  kNumber,      // a finite number
  kInteger,     // a whole number (the member is an integer type)
  kBool,        // true or false
  kString,      // any text
  kPath,        // text naming a file, a device or a socket
  kEnum,        // one of a few words
  kNumberList,  // an array of numbers in a range, strictly increasing
  kEnumList,    // an array of words, each one of a few
  kTextList,    // an array of non-empty texts without spaces (names: groups, users)
};

// The bounds of a number, or of each number of a list; each bound inclusive or exclusive.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_exclusive = false;
  bool hi_exclusive = false;
};
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }     // [lo, hi]
constexpr Range left_open(double lo, double hi) { return {lo, hi, true, false}; }   // (lo, hi]
constexpr Range right_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)
constexpr Range open_both(double lo, double hi) { return {lo, hi, true, true}; }    // (lo, hi)

// How a table words its messages: each configuration keeps the wording its users, scripts and
// tests already know.
enum class Wording : std::uint8_t {
  // "30 is above the 24 V maximum", "0 must be above 0 ms", "\"v2\" is not one of thesis|v1",
  // "expected a whole number, got 250.5" (250.0 is whole). A section's values are read before its
  // unknown keys are refused, with "(did you mean safety.overvoltage_v?)" for a near miss.
  kSentences,
  // "expected an integer in [100, 600000], got \"3s\"" (3000.0 is not an integer), "expected one
  // of loopback, cabin, got \"wifi\"". A section's unknown keys are refused first, listing the keys
  // allowed there.
  kIntervals,
};

// A value or key the table refused: where ("safety.overvoltage_v", "lockout_phases[1]") and what
// is wrong. The configuration adds its file's name and throws its own exception type.
class ParameterError : public std::runtime_error {
 public:
  ParameterError(std::string path, std::string problem);
  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

// One key, apart from where its value lives (the part of a row that needs no configuration type).
struct Parameter {
  std::string key;  // the dotted JSON path: "safety.overvoltage_v"
  Kind kind = Kind::kString;
  Range range;                       // kNumber, kInteger, and each value of a kNumberList
  std::string unit;                  // "V", "ms"; empty: none
  std::vector<std::string> choices;  // kEnum, kEnumList: the allowed words
  std::size_t min_count = 1;         // kNumberList: at least this many values
  std::string item;                  // kEnumList: what one word is, for messages ("phase name")
  std::string meaning;               // one line for the reference
  // A key whose default is no usable value ("" for a required seat id): the defaults document
  // shows this example instead, and the reference says there is no default.
  std::optional<nlohmann::json> example;
  // False for another spelling of a key that is in the document already (a limit in kPa instead
  // of ft): giving both would be an error, so the defaults document leaves it out.
  bool in_defaults = true;
};

// A key refused with a reason rather than a suggestion: one that moved or that only code sets.
struct RefusedKey {
  std::string key;  // dotted path
  std::string reason;
};

// The table's generic part, shared by every configuration type.
namespace config_table {
using Apply = std::function<void(std::size_t row, const nlohmann::json& value)>;
// Checks the keys present in document against the parameters and calls apply for each accepted
// value, in table order.
void read(const std::vector<Parameter>& parameters, const std::vector<RefusedKey>& refused,
          Wording wording, const nlohmann::json& document, const Apply& apply);
// The checks read makes, on a value set in code (numbers shown as "%g", not as JSON).
void check(const Parameter& parameter, Wording wording, const nlohmann::json& value);
// The document of every key with values[i] (or the example) at parameters[i].key, in table order.
nlohmann::ordered_json document(const std::vector<Parameter>& parameters,
                                const std::vector<nlohmann::json>& values);
// | key | default | range | unit | meaning |, one row per key, defaults[i] for parameters[i].
std::string markdown(const std::vector<Parameter>& parameters,
                     const std::vector<nlohmann::json>& defaults);

template <typename Object, typename Member, typename... Rest>
constexpr auto& member_of(Object& object, Member member, Rest... rest) {
  if constexpr (sizeof...(Rest) == 0) {
    return object.*member;
  } else {
    return member_of(object.*member, rest...);
  }
}
}  // namespace config_table

// A field of a nested struct as one accessor, const for a const config:
//   common::at(&AgentConfig::safety, &SafetyConfig::overvoltage_v)  // config.safety.overvoltage_v
template <typename... Members>
constexpr auto at(Members... members) {
  return [=](auto& object) -> auto& { return config_table::member_of(object, members...); };
}

template <typename Config>
class ConfigTable {
  template <typename Field>
  using Value = std::remove_cvref_t<std::invoke_result_t<Field, Config&>>;

 public:
  // A row: the key and where its value lives. `get` gives the value as JSON; `set` stores a value
  // the checks accepted.
  struct Row {
    Parameter parameter;
    std::function<nlohmann::json(const Config&)> get;
    std::function<void(Config&, const nlohmann::json&)> set;

    Row example(nlohmann::json value) && {
      parameter.example = std::move(value);
      return std::move(*this);
    }
    Row not_in_defaults() && {
      parameter.in_defaults = false;
      return std::move(*this);
    }
  };

  ConfigTable(std::vector<Row> rows, Wording wording, std::vector<RefusedKey> refused = {})
      : rows_(std::move(rows)), wording_(wording), refused_(std::move(refused)) {
    for (const Row& row : rows_) parameters_.push_back(row.parameter);
  }

  // Stores every key present in document (an object) into config; throws ParameterError.
  void read(const nlohmann::json& document, Config& config) const {
    config_table::read(
        parameters_, refused_, wording_, document,
        [&](std::size_t i, const nlohmann::json& value) { rows_[i].set(config, value); });
  }
  // The table's checks on config's values (set in code or on the command line); throws
  // ParameterError naming the first key that fails.
  void check(const Config& config) const {
    for (const Row& row : rows_) config_table::check(row.parameter, wording_, row.get(config));
  }
  // The defaults of a default-constructed Config as a JSON document with every key, indented by
  // two, ending in a newline.
  std::string defaults_json() const {
    return config_table::document(parameters_, values(Config{})).dump(2) + "\n";
  }
  std::string reference_markdown() const {
    return config_table::markdown(parameters_, values(Config{}));
  }
  const std::vector<Parameter>& parameters() const { return parameters_; }

  // ---- rows; `field` is a member pointer (&Config::rate_hz) or an accessor (common::at) ----

  template <typename Field>
  static Row number(std::string key, Field field, Range range, std::string unit,
                    std::string meaning) {
    using T = Value<Field>;
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    Parameter p = parameter(std::move(key), std::is_integral_v<T> ? Kind::kInteger : Kind::kNumber,
                            std::move(meaning));
    p.range = range;
    p.unit = std::move(unit);
    return {std::move(p), getter(field), [field](Config& c, const nlohmann::json& v) {
              std::invoke(field, c) = static_cast<T>(v.get<double>());
            }};
  }

  template <typename Field>
  static Row boolean(std::string key, Field field, std::string meaning) {
    static_assert(std::is_same_v<Value<Field>, bool>);
    return plain(Kind::kBool, std::move(key), field, std::move(meaning));
  }

  template <typename Field>
  static Row text(std::string key, Field field, std::string meaning) {
    static_assert(std::is_same_v<Value<Field>, std::string>);
    return plain(Kind::kString, std::move(key), field, std::move(meaning));
  }

  template <typename Field>
  static Row path(std::string key, Field field, std::string meaning) {
    static_assert(std::is_same_v<Value<Field>, std::string>);
    return plain(Kind::kPath, std::move(key), field, std::move(meaning));
  }

  // An enum member: each word with its value, in the order the reference lists them.
  template <typename Field>
  static Row choice(std::string key, Field field,
                    std::vector<std::pair<std::string, Value<Field>>> words, std::string meaning) {
    Parameter p = parameter(std::move(key), Kind::kEnum, std::move(meaning));
    for (const auto& word : words) p.choices.push_back(word.first);
    return {std::move(p),
            [field, words](const Config& c) {
              for (const auto& [name, value] : words) {
                if (std::invoke(field, c) == value) return nlohmann::json(name);
              }
              return nlohmann::json(nullptr);
            },
            [field, words](Config& c, const nlohmann::json& v) {
              for (const auto& [name, value] : words) {
                if (v.get<std::string>() == name) std::invoke(field, c) = value;
              }
            }};
  }

  // A std::string member holding one of a few words.
  template <typename Field>
  static Row string_choice(std::string key, Field field, std::vector<std::string> words,
                           std::string meaning) {
    Row row = plain(Kind::kEnum, std::move(key), field, std::move(meaning));
    row.parameter.choices = std::move(words);
    return row;
  }

  // A std::vector<double> member: at least min_count numbers, each in range, strictly increasing.
  template <typename Field>
  static Row increasing_numbers(std::string key, Field field, Range range, std::string unit,
                                std::size_t min_count, std::string meaning) {
    static_assert(std::is_same_v<Value<Field>, std::vector<double>>);
    Row row = plain(Kind::kNumberList, std::move(key), field, std::move(meaning));
    row.parameter.range = range;
    row.parameter.unit = std::move(unit);
    row.parameter.min_count = min_count;
    return row;
  }

  // A number stored in another form than it is written (a limit in kPa kept in ft): the caller
  // converts both ways.
  static Row converted_number(std::string key, Range range, std::string unit, std::string meaning,
                              std::function<nlohmann::json(const Config&)> get,
                              std::function<void(Config&, const nlohmann::json&)> set) {
    Parameter p = parameter(std::move(key), Kind::kNumber, std::move(meaning));
    p.range = range;
    p.unit = std::move(unit);
    return {std::move(p), std::move(get), std::move(set)};
  }

  // A std::vector<std::string> member: names, each non-empty and without spaces; item names one
  // in messages ("group name").
  template <typename Field>
  static Row names(std::string key, Field field, std::string item, std::string meaning) {
    static_assert(std::is_same_v<Value<Field>, std::vector<std::string>>);
    Row row = plain(Kind::kTextList, std::move(key), field, std::move(meaning));
    row.parameter.item = std::move(item);
    return row;
  }

  // An array of words, each one of choices, stored as the caller converts it (a set of flags);
  // item names one word in messages ("phase name").
  static Row word_list(std::string key, std::vector<std::string> choices, std::string item,
                       std::string meaning, std::function<nlohmann::json(const Config&)> get,
                       std::function<void(Config&, const nlohmann::json&)> set) {
    Parameter p = parameter(std::move(key), Kind::kEnumList, std::move(meaning));
    p.choices = std::move(choices);
    p.item = std::move(item);
    return {std::move(p), std::move(get), std::move(set)};
  }

 private:
  static Parameter parameter(std::string key, Kind kind, std::string meaning) {
    Parameter p;
    p.key = std::move(key);
    p.kind = kind;
    p.meaning = std::move(meaning);
    return p;
  }

  template <typename Field>
  static std::function<nlohmann::json(const Config&)> getter(Field field) {
    return [field](const Config& c) { return nlohmann::json(std::invoke(field, c)); };
  }

  // A member stored as written: JSON's own conversion both ways.
  template <typename Field>
  static Row plain(Kind kind, std::string key, Field field, std::string meaning) {
    return {parameter(std::move(key), kind, std::move(meaning)), getter(field),
            [field](Config& c, const nlohmann::json& v) {
              std::invoke(field, c) = v.get<Value<Field>>();
            }};
  }

  std::vector<nlohmann::json> values(const Config& config) const {
    std::vector<nlohmann::json> out;
    out.reserve(rows_.size());
    for (const Row& row : rows_) out.push_back(row.get(config));
    return out;
  }

  std::vector<Row> rows_;
  std::vector<Parameter> parameters_;
  Wording wording_;
  std::vector<RefusedKey> refused_;
};

}  // namespace common
