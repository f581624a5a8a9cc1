#include "cabin_panel/seat_layout.hpp"

#include <algorithm>
#include <charconv>
#include <set>

#include "pki/names.hpp"

namespace cabin_panel {

std::pair<int, std::string> split_seat_id(std::string_view seat_id) {
  if (!pki::is_valid_seat_id(seat_id)) {
    throw LayoutError("'" + std::string(seat_id) + "' is not a seat id (row 1..999, letter A..K)");
  }
  int row = 0;
  std::from_chars(seat_id.data(), seat_id.data() + seat_id.size() - 1, row);
  return {row, std::string(seat_id.substr(seat_id.size() - 1))};
}

namespace {

std::vector<std::vector<std::string>> default_groups(const std::set<std::string>& letters) {
  const std::vector<std::string> l(letters.begin(), letters.end());
  std::vector<std::size_t> sizes;
  if (l.size() <= 1) {
    sizes = {l.size()};
  } else if (l.size() <= 4) {
    sizes = {l.size() / 2, l.size() - l.size() / 2};
  } else if (l.size() <= 6) {
    sizes = {l.size() / 2, l.size() - l.size() / 2};
  } else {
    const std::size_t side = std::min<std::size_t>(3, (l.size() - 1) / 3);
    sizes = {side, l.size() - 2 * side, side};
  }
  std::vector<std::vector<std::string>> groups;
  std::size_t at = 0;
  for (const std::size_t n : sizes) {
    if (n == 0) continue;
    groups.emplace_back(l.begin() + static_cast<long>(at), l.begin() + static_cast<long>(at + n));
    at += n;
  }
  return groups;
}

std::vector<std::vector<std::string>> parse_groups(std::string_view spec) {
  std::vector<std::vector<std::string>> groups(1);
  std::set<char> seen;
  for (const char c : spec) {
    if (c == '-') {
      if (groups.back().empty())
        throw LayoutError("layout '" + std::string(spec) + "': empty group");
      groups.emplace_back();
    } else if (c >= 'A' && c <= 'K') {
      if (!seen.insert(c).second) {
        throw LayoutError("layout '" + std::string(spec) + "': letter " + c + " twice");
      }
      groups.back().emplace_back(1, c);
    } else {
      throw LayoutError("layout '" + std::string(spec) + "': '" + c +
                        "' is neither a seat letter A..K nor '-' (an aisle)");
    }
  }
  if (groups.back().empty()) throw LayoutError("layout '" + std::string(spec) + "': empty group");
  return groups;
}

}  // namespace

SeatLayout make_layout(const std::vector<std::string>& seats, std::string_view groups_spec) {
  SeatLayout layout;
  std::set<int> rows;
  std::set<std::string> letters;
  std::vector<std::pair<int, std::string>> ids;
  for (const std::string& id : seats) {
    auto split = split_seat_id(id);
    rows.insert(split.first);
    letters.insert(split.second);
    ids.push_back(std::move(split));
  }
  layout.groups = groups_spec.empty() ? default_groups(letters) : parse_groups(groups_spec);
  if (!groups_spec.empty()) {
    for (const auto& [row, letter] : ids) {
      const bool found = std::any_of(layout.groups.begin(), layout.groups.end(), [&](auto& g) {
        return std::find(g.begin(), g.end(), letter) != g.end();
      });
      if (!found) {
        throw LayoutError("seat " + std::to_string(row) + letter + ": letter " + letter +
                          " is not in the layout '" + std::string(groups_spec) + "'");
      }
    }
  }
  layout.rows.assign(rows.begin(), rows.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (const auto& [row, letter] : ids) layout.seats.push_back(std::to_string(row) + letter);
  return layout;
}

nlohmann::json to_json(const SeatLayout& layout) {
  return {{"rows", layout.rows}, {"groups", layout.groups}};
}

}  // namespace cabin_panel
