#include "common/config_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace common {

ParameterError::ParameterError(std::string path, std::string problem)
    : std::runtime_error(path + ": " + problem),
      path_(std::move(path)),
      problem_(std::move(problem)) {}

namespace config_table {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw ParameterError(path, problem);
}

// "%g": the form every message of the project gives numbers in.
std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// The reference's form: whole numbers in full (86400000, not 8.64e+07), others as "%g".
std::string reference_number(double value) {
  if (std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 1e15) {
    return std::to_string(static_cast<long long>(value));
  }
  return number_text(value);
}

std::string join(const std::vector<std::string>& words, std::string_view separator,
                 std::string_view quote = "") {
  std::string out;
  for (const std::string& word : words) {
    if (!out.empty()) out += separator;
    out += std::string(quote) + word + std::string(quote);
  }
  return out;
}

std::string interval(const Range& range, std::string (*bound)(double)) {
  return (range.lo_exclusive ? "(" : "[") + bound(range.lo) + ", " + bound(range.hi) +
         (range.hi_exclusive ? ")" : "]");
}
std::string integer_text(double value) { return std::to_string(static_cast<long long>(value)); }

bool below(const Range& range, double v) {
  return range.lo_exclusive ? v <= range.lo : v < range.lo;
}
bool above(const Range& range, double v) {
  return range.hi_exclusive ? v >= range.hi : v > range.hi;
}

bool is_choice(const Parameter& p, const json& value) {
  return value.is_string() &&
         std::find(p.choices.begin(), p.choices.end(), value.get<std::string>()) != p.choices.end();
}

// How a message shows the offending value: as written in the file, or, set in code, as "%g"
// (a double 200 is "200", not JSON's "200.0").
std::string shown(const json& value, bool from_code) {
  return from_code && value.is_number_float() ? number_text(value.get<double>()) : value.dump();
}

void check_number(const Parameter& p, Wording wording, const json& value, const std::string& path,
                  bool from_code) {
  const Range& r = p.range;
  const bool integer = p.kind == Kind::kInteger;
  if (wording == Wording::kIntervals) {
    const bool ok = integer ? value.is_number_integer() : value.is_number();
    const double v = ok ? value.get<double>() : 0.0;
    if (!ok || !std::isfinite(v) || below(r, v) || above(r, v)) {
      fail(path, std::string(integer ? "expected an integer in " : "expected a number in ") +
                     interval(r, integer ? integer_text : number_text) + ", got " + value.dump());
    }
    return;
  }
  if (!value.is_number()) fail(path, "expected a number, got " + value.dump());
  const double v = value.get<double>();
  if (!std::isfinite(v)) fail(path, "expected a finite number");
  if (integer && v != std::floor(v)) fail(path, "expected a whole number, got " + value.dump());
  const std::string unit = p.unit.empty() ? "" : " " + p.unit;
  if (below(r, v)) {
    fail(path, shown(value, from_code) +
                   (r.lo_exclusive ? " must be above " + number_text(r.lo) + unit
                                   : " is below the " + number_text(r.lo) + unit + " minimum"));
  }
  if (above(r, v)) {
    fail(path, shown(value, from_code) +
                   (r.hi_exclusive ? " must be below " + number_text(r.hi) + unit
                                   : " is above the " + number_text(r.hi) + unit + " maximum"));
  }
}

void check_number_list(const Parameter& p, Wording wording, const json& value,
                       const std::string& path) {
  const Range& r = p.range;
  const std::string unit = p.unit.empty() ? "" : " " + p.unit;
  const std::string expected = wording == Wording::kIntervals
                                   ? "expected an array of numbers in " + interval(r, number_text)
                                   : std::string("expected an array of numbers");
  if (!value.is_array()) fail(path, expected + ", got " + value.dump());
  std::vector<double> seen;
  for (const json& x : value) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      fail(path, wording == Wording::kIntervals ? expected + ", got " + x.dump()
                                                : "expected numbers, got " + x.dump());
    }
    const double v = x.get<double>();
    if (below(r, v) || above(r, v)) {
      fail(path, wording == Wording::kIntervals ? expected + ", got " + x.dump()
                                                : x.dump() + " is outside " + number_text(r.lo) +
                                                      ".." + number_text(r.hi) + unit);
    }
    if (!seen.empty() && v <= seen.back()) {
      fail(path,
           "must be strictly increasing (" + x.dump() + " after " + number_text(seen.back()) + ")");
    }
    seen.push_back(v);
  }
  if (seen.size() < p.min_count) {
    fail(path, "needs at least " + std::to_string(p.min_count) + " value(s), got " +
                   std::to_string(seen.size()));
  }
}

void check_enum(const Parameter& p, Wording wording, const json& value, const std::string& path) {
  if (is_choice(p, value)) return;
  if (wording == Wording::kIntervals) {
    if (!value.is_string()) fail(path, "expected a string, got " + value.dump());
    fail(path, "expected one of " + join(p.choices, ", ") + ", got " + value.dump());
  }
  if (!value.is_string()) fail(path, "expected one of " + join(p.choices, "|"));
  fail(path, value.dump() + " is not one of " + join(p.choices, "|"));
}

void check_enum_list(const Parameter& p, Wording wording, const json& value,
                     const std::string& path) {
  if (!value.is_array()) fail(path, "expected an array of " + p.item + "s, got " + value.dump());
  for (std::size_t i = 0; i < value.size(); ++i) {
    const json& word = value[i];
    if (is_choice(p, word)) continue;
    const std::string where = path + "[" + std::to_string(i) + "]";
    if (wording == Wording::kIntervals) {
      fail(where, "expected a " + p.item + " (" + join(p.choices, ", ") + "), got " + word.dump());
    }
    fail(where, word.dump() + " is not one of " + join(p.choices, "|"));
  }
}

void check_name_list(const Parameter& p, const json& value, const std::string& path) {
  if (!value.is_array()) fail(path, "expected an array of " + p.item + "s, got " + value.dump());
  for (std::size_t i = 0; i < value.size(); ++i) {
    const json& name = value[i];
    const bool ok = name.is_string() && !name.get<std::string>().empty() &&
                    name.get<std::string>().find_first_of(" \t\n") == std::string::npos;
    if (!ok) {
      fail(path + "[" + std::to_string(i) + "]",
           "expected a " + p.item + " (text without spaces), got " + name.dump());
    }
  }
}

void check_value(const Parameter& p, Wording wording, const json& value, const std::string& path,
                 bool from_code) {
  switch (p.kind) {
    case Kind::kNumber:
    case Kind::kInteger:
      check_number(p, wording, value, path, from_code);
      return;
    case Kind::kBool:
      if (!value.is_boolean()) fail(path, "expected true or false, got " + value.dump());
      return;
    case Kind::kString:
    case Kind::kPath:
      if (!value.is_string()) fail(path, "expected a string, got " + value.dump());
      return;
    case Kind::kEnum:
      check_enum(p, wording, value, path);
      return;
    case Kind::kNumberList:
      check_number_list(p, wording, value, path);
      return;
    case Kind::kEnumList:
      check_enum_list(p, wording, value, path);
      return;
    case Kind::kTextList:
      check_name_list(p, value, path);
      return;
  }
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// A key directly inside a section: a parameter (row) or a nested section (no row).
struct Child {
  std::string name;
  std::optional<std::size_t> row;
};

// The section's keys in the order the table first names them.
std::vector<Child> children(const std::vector<Parameter>& parameters, const std::string& prefix) {
  std::vector<Child> out;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string& key = parameters[i].key;
    if (key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = key.substr(prefix.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos) {
      out.push_back({rest, i});
      continue;
    }
    const std::string section = rest.substr(0, dot);
    const bool known = std::any_of(out.begin(), out.end(),
                                   [&](const Child& c) { return !c.row && c.name == section; });
    if (!known) out.push_back({section, std::nullopt});
  }
  return out;
}

class Reader {
 public:
  Reader(const std::vector<Parameter>& parameters, const std::vector<RefusedKey>& refused,
         Wording wording, const Apply& apply)
      : parameters_(parameters), refused_(refused), wording_(wording), apply_(apply) {}

  void section(const std::string& prefix, const json& object) const {
    if (!object.is_object()) {
      const bool top = prefix.empty();
      const std::string where = top ? (wording_ == Wording::kIntervals ? "the file" : "(top level)")
                                    : prefix.substr(0, prefix.size() - 1);
      fail(where, wording_ == Wording::kIntervals ? std::string("expected an object")
                                                  : "expected an object, got " + object.dump());
    }
    const std::vector<Child> keys = children(parameters_, prefix);
    if (wording_ == Wording::kIntervals) refuse_unknown(prefix, object, keys);
    for (const Child& child : keys) {
      const auto it = object.find(child.name);
      if (it == object.end()) continue;
      if (!child.row) {
        section(prefix + child.name + ".", *it);
        continue;
      }
      check_value(parameters_[*child.row], wording_, *it, prefix + child.name, false);
      apply_(*child.row, *it);
    }
    if (wording_ == Wording::kSentences) refuse_unknown(prefix, object, keys);
  }

 private:
  // Anything else is a typo or a key from another version.
  void refuse_unknown(const std::string& prefix, const json& object,
                      const std::vector<Child>& keys) const {
    for (const auto& item : object.items()) {
      // A named copy, not a structured binding: clang 14 cannot capture those in a lambda.
      const std::string& key = item.key();
      const bool known =
          std::any_of(keys.begin(), keys.end(), [&](const Child& c) { return c.name == key; });
      if (known) continue;
      const std::string path = prefix + key;
      for (const RefusedKey& r : refused_) {
        if (r.key == path) fail(path, "unknown key: " + r.reason);
      }
      if (wording_ == Wording::kIntervals) {
        std::vector<std::string> names;
        for (const Child& c : keys) names.push_back(c.name);
        fail(path, "unknown key (allowed here: " + join(names, ", ") + ")");
      }
      const std::string* best = nullptr;
      std::size_t best_distance = 3;  // suggest only close matches
      for (const Child& c : keys) {
        const std::size_t d = edit_distance(key, c.name);
        if (d < best_distance) {
          best_distance = d;
          best = &c.name;
        }
      }
      fail(path, best == nullptr ? std::string("unknown key")
                                 : "unknown key (did you mean " + prefix + *best + "?)");
    }
  }

  const std::vector<Parameter>& parameters_;
  const std::vector<RefusedKey>& refused_;
  Wording wording_;
  const Apply& apply_;
};

std::string cell(std::string text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string default_text(const Parameter& p, const json& value) {
  if (p.example) {
    return "(none; e.g. `" +
           (p.example->is_string() ? p.example->get<std::string>() : p.example->dump()) + "`)";
  }
  switch (p.kind) {
    case Kind::kNumber:
    case Kind::kInteger:
      return reference_number(value.get<double>());
    case Kind::kBool:
      return value.get<bool>() ? "`true`" : "`false`";
    case Kind::kString:
    case Kind::kPath:
    case Kind::kEnum: {
      const std::string text = value.get<std::string>();
      return text.empty() ? "`\"\"`" : "`" + text + "`";
    }
    case Kind::kNumberList: {
      std::vector<std::string> numbers;
      for (const json& x : value) numbers.push_back(reference_number(x.get<double>()));
      return "[" + join(numbers, ", ") + "]";
    }
    case Kind::kEnumList:
    case Kind::kTextList: {
      std::vector<std::string> words;
      for (const json& x : value) words.push_back(x.get<std::string>());
      return words.empty() ? "(none)" : join(words, ", ", "`");
    }
  }
  return "";
}

std::string range_text(const Parameter& p) {
  switch (p.kind) {
    case Kind::kNumber:
      return interval(p.range, reference_number);
    case Kind::kInteger:
      return interval(p.range, reference_number) + ", integer";
    case Kind::kBool:
      return "`true`, `false`";
    case Kind::kString:
      return "text";
    case Kind::kPath:
      return "path";
    case Kind::kEnum:
      return join(p.choices, ", ", "`");
    case Kind::kNumberList:
      return "each in " + interval(p.range, reference_number) + ", increasing, at least " +
             std::to_string(p.min_count) + (p.min_count == 1 ? " value" : " values");
    case Kind::kEnumList:
      return "any of " + join(p.choices, ", ", "`");
    case Kind::kTextList:
      return "list of " + p.item + "s";
  }
  return "";
}

}  // namespace

void read(const std::vector<Parameter>& parameters, const std::vector<RefusedKey>& refused,
          Wording wording, const json& document, const Apply& apply) {
  Reader(parameters, refused, wording, apply).section("", document);
}

void check(const Parameter& parameter, Wording wording, const json& value) {
  check_value(parameter, wording, value, parameter.key, true);
}

nlohmann::ordered_json document(const std::vector<Parameter>& parameters,
                                const std::vector<json>& values) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const Parameter& p = parameters[i];
    if (!p.in_defaults) continue;
    nlohmann::ordered_json* node = &out;
    std::size_t start = 0;
    for (auto dot = p.key.find('.'); dot != std::string::npos; dot = p.key.find('.', start)) {
      node = &(*node)[p.key.substr(start, dot - start)];
      start = dot + 1;
    }
    (*node)[p.key.substr(start)] = nlohmann::ordered_json(p.example ? *p.example : values[i]);
  }
  return out;
}

std::string markdown(const std::vector<Parameter>& parameters, const std::vector<json>& defaults) {
  std::string out = "| key | default | range | unit | meaning |\n| --- | --- | --- | --- | --- |\n";
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const Parameter& p = parameters[i];
    out += "| `" + cell(p.key) + "` | " + cell(default_text(p, defaults[i])) + " | " +
           cell(range_text(p)) + " | " + cell(p.unit) + " | " + cell(p.meaning) + " |\n";
  }
  return out;
}

}  // namespace config_table
}  // namespace common
