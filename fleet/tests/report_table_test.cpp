#include "fleet/report_table.hpp"

#include <gtest/gtest.h>

namespace {

fleet::ReportTable sample() {
  fleet::ReportTable t{{{"aircraft_id"}, {"seat_id"}, {"age_days", true}}};
  t.rows.push_back({"C-GSEA", "12C", "120"});
  t.rows.push_back({"C-FTJP", std::nullopt, std::nullopt});
  t.rows.push_back({"C-G,\"Q\"", "1A", "7"});
  return t;
}

TEST(ReportTable, TextAlignsColumnsAndMarksNoValue) {
  EXPECT_EQ(fleet::to_text(sample()),
            "aircraft_id  seat_id  age_days\n"
            "C-GSEA       12C      120\n"
            "C-FTJP       -        -\n"
            "C-G,\"Q\"      1A       7\n");
  EXPECT_EQ(fleet::to_text(fleet::ReportTable{{{"a"}}}), "(none)\n");
}

TEST(ReportTable, JsonHasNumbersAsNumbersAndNull) {
  EXPECT_EQ(fleet::to_json(sample()),
            "[\n  {\n    \"age_days\": 120,\n    \"aircraft_id\": \"C-GSEA\",\n    \"seat_id\": "
            "\"12C\"\n  },\n  {\n    \"age_days\": null,\n    \"aircraft_id\": \"C-FTJP\",\n    "
            "\"seat_id\": null\n  },\n  {\n    \"age_days\": 7,\n    \"aircraft_id\": "
            "\"C-G,\\\"Q\\\"\",\n    \"seat_id\": \"1A\"\n  }\n]\n");
  EXPECT_EQ(fleet::to_json(fleet::ReportTable{{{"a"}}}), "[]\n");
}

TEST(ReportTable, CsvQuotesWhatNeedsIt) {
  EXPECT_EQ(fleet::to_csv(sample()),
            "aircraft_id,seat_id,age_days\nC-GSEA,12C,120\nC-FTJP,,\n\"C-G,\"\"Q\"\"\",1A,7\n");
}

}  // namespace
