// The checks every JSON file format of the project makes on its fields, with one wording:
// "<where>: missing field 'rows'", "<where>: field 'rows' has the wrong type (string)". The
// caller chooses the exception type, so each format keeps its own (MatSpecError,
// CalibrationError, ...), as its layer's error rule says.
//
//   const int rows = common::json_field<int, MatSpecError>(root, "rows", path);
#pragma once

#include <nlohmann/json.hpp>
#include <string>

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

}  // namespace common
