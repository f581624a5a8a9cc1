#include "fleet/report_table.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace fleet {

std::string to_text(const ReportTable& table) {
  if (table.rows.empty()) return "(none)\n";
  std::vector<std::size_t> width(table.columns.size());
  for (std::size_t c = 0; c < table.columns.size(); ++c) width[c] = table.columns[c].name.size();
  for (const auto& row : table.rows) {
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) {
      width[c] = std::max(width[c], row[c] ? row[c]->size() : 1);
    }
  }
  std::string out;
  const auto line = [&](const auto& cell_of) {
    for (std::size_t c = 0; c < width.size(); ++c) {
      std::string cell = cell_of(c);
      if (c + 1 < width.size()) cell.resize(width[c], ' ');
      out += cell;
      if (c + 1 < width.size()) out += "  ";
    }
    out += '\n';
  };
  line([&](std::size_t c) { return table.columns[c].name; });
  for (const auto& row : table.rows) {
    line([&](std::size_t c) { return c < row.size() && row[c] ? *row[c] : std::string("-"); });
  }
  return out;
}

std::string to_json(const ReportTable& table) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& row : table.rows) {
    nlohmann::json object = nlohmann::json::object();
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const auto& cell = c < row.size() ? row[c] : std::nullopt;
      if (!cell) {
        object[table.columns[c].name] = nullptr;
      } else if (table.columns[c].numeric) {
        object[table.columns[c].name] = nlohmann::json::parse(*cell, nullptr, false);
        if (object[table.columns[c].name].is_discarded()) object[table.columns[c].name] = *cell;
      } else {
        object[table.columns[c].name] = *cell;
      }
    }
    out.push_back(std::move(object));
  }
  return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

namespace {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

}  // namespace

std::string to_csv(const ReportTable& table) {
  std::string out;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (c > 0) out += ',';
    out += csv_field(table.columns[c].name);
  }
  out += '\n';
  for (const auto& row : table.rows) {
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      if (c > 0) out += ',';
      if (c < row.size() && row[c]) out += csv_field(*row[c]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace fleet
