// How the cabin is laid out for the seat map: its rows and its seat letters in groups between
// aisles. The seats come from the hub's seat map file (pki::read_seat_map), or from the hub's
// status when there is none; the aisles from a spec such as "ABC-DEF" (a '-' is an aisle), or,
// without one, from the letters in use: up to 4 letters 2-2, up to 6 3-3, more 3-4-3.
//
//   cabin_panel::SeatLayout layout = cabin_panel::make_layout(seats, "ABC-DEFG-HJK");
//   layout.groups;  // {{"A","B","C"}, {"D","E","F","G"}, {"H","J","K"}}
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace cabin_panel {

class LayoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SeatLayout {
  std::vector<int> rows;                         // ascending
  std::vector<std::vector<std::string>> groups;  // letters, left to right, an aisle between
  std::vector<std::string> seats;                // the seat ids, row by row
};

// "12C" -> {12, "C"}; throws LayoutError for an id that is not a seat's.
std::pair<int, std::string> split_seat_id(std::string_view seat_id);

// Throws LayoutError for a bad spec ("ABC-DEF" letters A..K, each once) or a seat whose letter
// the spec lacks.
SeatLayout make_layout(const std::vector<std::string>& seats, std::string_view groups_spec = "");

nlohmann::json to_json(const SeatLayout& layout);  // {"rows": [...], "groups": [[...], ...]}

}  // namespace cabin_panel
