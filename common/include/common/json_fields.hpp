// The checks every JSON file format of the project makes on its fields, with one wording:
// "<where>: missing field 'rows'", "<where>: field 'rows' has the wrong type (string)". The
// caller chooses the exception type, so each format keeps its own (MatSpecError,
// CalibrationError, ...), as its layer's error rule says.
//
//   const int rows = common::json_field<int, MatSpecError>(root, "rows", path);
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace common {

// Throws Error("<where>: <what>").
template <typename Error>
[[noreturn]] void json_fail(const std::string& where, const std::string& what) {
  throw Error(where + ": " + what);
}

// The field `key` of `object` as a T; throws Error when `object` is not an object, lacks the
// field, or holds it as another type.
template <typename T, typename Error>
T json_field(const nlohmann::json& object, const char* key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    json_fail<Error>(where, std::string("missing field '") + key + "'");
  }
  try {
    return object.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    json_fail<Error>(where, std::string("field '") + key + "' has the wrong type (" +
                                object.at(key).type_name() + ")");
  }
}

// The text of one of the project's JSON file formats as its top-level object, checked to say
// {"format": `format`, ...}; throws Error("<origin>: not valid JSON: ..."), "<origin>: expected a
// JSON object" or "<origin>: field 'format' must be \"seat-mat\"".
template <typename Error>
nlohmann::json json_document(std::string_view text, const std::string& origin,
                             const std::string& format) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {  // parse_error, out_of_range (1e999)
    json_fail<Error>(origin, std::string("not valid JSON: ") + error.what());
  }
  if (!root.is_object()) json_fail<Error>(origin, "expected a JSON object");
  if (json_field<std::string, Error>(root, "format", origin) != format) {
    json_fail<Error>(origin, "field 'format' must be \"" + format + "\"");
  }
  return root;
}

}  // namespace common
