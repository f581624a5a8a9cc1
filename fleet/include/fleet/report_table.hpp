// A query's answer as a table of text cells, and its three printed forms: aligned text for a
// person, JSON (an array of objects, numbers as numbers) and CSV (RFC 4180) for programs.
// Pure. fleet-ctl prints every answer through here.
//
//   fleet::ReportTable t{{{"aircraft_id"}, {"confirmed_seq", true}}};
//   t.rows.push_back({"C-GSEA", "41"});
//   std::cout << fleet::to_csv(t);   // aircraft_id,confirmed_seq\nC-GSEA,41\n
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace fleet {

struct ReportColumn {
  std::string name{};
  bool numeric = false;  // JSON prints it as a number
};

struct ReportTable {
  std::vector<ReportColumn> columns{};
  std::vector<std::vector<std::optional<std::string>>> rows{};  // nullopt: no value (NULL)
};

std::string to_text(const ReportTable& table);  // "-" for no value; "(none)" for no rows
std::string to_json(const ReportTable& table);  // null for no value
std::string to_csv(const ReportTable& table);   // empty field for no value

}  // namespace fleet
