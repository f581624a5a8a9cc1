#include "common/json_fields.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {

struct FormatError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string message_of(const nlohmann::json& object, const char* key) {
  try {
    (void)common::json_field<int, FormatError>(object, key, "mat.json");
  } catch (const FormatError& error) {
    return error.what();
  }
  return "no error";
}

TEST(JsonField, GivesTheFieldAsTheAskedType) {
  const auto object = nlohmann::json::parse(R"({"rows": 12, "name": "thesis"})");
  EXPECT_EQ((common::json_field<int, FormatError>(object, "rows", "mat.json")), 12);
  EXPECT_EQ((common::json_field<std::string, FormatError>(object, "name", "mat.json")), "thesis");
}

TEST(JsonField, SaysWhereAndWhatIsWrongInTheCallersErrorType) {
  const auto object = nlohmann::json::parse(R"({"rows": "twelve"})");
  EXPECT_EQ(message_of(object, "cols"), "mat.json: missing field 'cols'");
  EXPECT_EQ(message_of(object, "rows"), "mat.json: field 'rows' has the wrong type (string)");
  EXPECT_EQ(message_of(nlohmann::json::array(), "rows"), "mat.json: missing field 'rows'");
}

std::string document_error(std::string_view text) {
  try {
    (void)common::json_document<FormatError>(text, "mat.json", "seat-mat");
  } catch (const FormatError& error) {
    return error.what();
  }
  return "no error";
}

TEST(JsonDocument, GivesTheObjectOfTheRightFormat) {
  const auto root =
      common::json_document<FormatError>(R"({"format": "seat-mat", "rows": 2})", "m", "seat-mat");
  EXPECT_EQ(root.at("rows"), 2);
}

TEST(JsonDocument, RefusesBrokenTextOtherValuesAndOtherFormats) {
  EXPECT_EQ(document_error("{").rfind("mat.json: not valid JSON: ", 0), 0u);
  EXPECT_EQ(document_error("[1]"), "mat.json: expected a JSON object");
  EXPECT_EQ(document_error(R"({"format": "seat-calibration"})"),
            "mat.json: field 'format' must be \"seat-mat\"");
  EXPECT_EQ(document_error("{}"), "mat.json: missing field 'format'");
}

TEST(JsonDocument, ANumberBeyondADoubleIsNotValidJson) {
  // The parser throws out_of_range for it, not parse_error: it must still be the format's error.
  EXPECT_EQ(
      document_error(R"({"format": "seat-mat", "rows": 1e999})")
          .rfind("mat.json: not valid JSON: [json.exception.out_of_range.406] number overflow", 0),
      0u);
}

}  // namespace
