#include "pki/names.hpp"

#include <cctype>
#include <map>

#include "common/files.hpp"
#include "common/numbers.hpp"
#include "pki/error.hpp"

namespace pki {
namespace {

constexpr std::size_t kMaxMemberName = 32;
constexpr std::size_t kMaxCabinName = 64;

bool is_member_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxMemberName) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
    if (!ok) return false;
  }
  return true;
}

struct Seat {
  int row;
  char letter;
};

// Why `id` is not a seat id, in words; empty when it is one.
std::string seat_problem(std::string_view id) {
  const std::string quoted = "'" + std::string(id) + "'";
  if (id.size() < 2) return quoted + ": a seat id is a row and a letter, e.g. 12C";
  const char letter = id.back();
  const std::string_view row = id.substr(0, id.size() - 1);
  for (const unsigned char c : row) {
    if (!std::isdigit(c)) return quoted + ": a seat id is a row and a letter, e.g. 12C";
  }
  if (row.front() == '0') {
    return quoted + (row.find_first_not_of('0') == std::string_view::npos
                         ? ": the row must be 1..999"
                         : ": the row has a leading zero");
  }
  if (row.size() > 3) return quoted + ": the row must be 1..999";
  if (letter < 'A' || letter > 'K') return quoted + ": the seat letter must be A..K";
  return {};
}

Seat seat_parts(std::string_view id) {
  return {common::parse_number<int>(id.substr(0, id.size() - 1)).value_or(0), id.back()};
}

}  // namespace

std::string_view to_string(NodeKind kind) {
  switch (kind) {
    case NodeKind::kHub:
      return "hub";
    case NodeKind::kSeat:
      return "seat";
    case NodeKind::kCrew:
      return "crew";
    case NodeKind::kTech:
      return "tech";
  }
  return "unknown";
}

bool is_valid_seat_id(std::string_view id) { return seat_problem(id).empty(); }

std::optional<NodeKind> node_kind(std::string_view node) {
  if (node == kHubNode) return NodeKind::kHub;
  if (node.starts_with("seat-") && is_valid_seat_id(node.substr(5))) return NodeKind::kSeat;
  if (node.starts_with("crew-") && is_member_name(node.substr(5))) return NodeKind::kCrew;
  if (node.starts_with("tech-") && is_member_name(node.substr(5))) return NodeKind::kTech;
  return std::nullopt;
}

std::string_view seat_of_node(std::string_view node) {
  return node_kind(node) == NodeKind::kSeat ? node.substr(5) : std::string_view{};
}

std::string seat_node(std::string_view seat_id) { return "seat-" + std::string(seat_id); }

bool is_valid_cabin_name(std::string_view cabin) {
  if (cabin.empty() || cabin.size() > kMaxCabinName) return false;
  for (const unsigned char c : cabin) {
    if (!std::isalnum(c) && c != '.' && c != '_' && c != '-') return false;
  }
  return true;
}

std::vector<std::string> parse_seat_range(std::string_view range) {
  const auto bad = [&](const std::string& why) {
    return PkiError("seat range '" + std::string(range) + "': " + why, ErrorKind::kBadInput);
  };
  const std::size_t dash = range.find('-');
  const std::string_view first = range.substr(0, dash);
  const std::string_view last = dash == std::string_view::npos ? first : range.substr(dash + 1);
  for (const std::string_view id : {first, last}) {
    if (const std::string problem = seat_problem(id); !problem.empty()) throw bad(problem);
  }
  const Seat a = seat_parts(first);
  const Seat b = seat_parts(last);
  if (a.row > b.row) throw bad("the first row is after the last (write it low to high)");
  if (a.letter > b.letter) throw bad("the first letter is after the last (write it A to K)");
  std::vector<std::string> seats;
  for (int row = a.row; row <= b.row; ++row) {
    for (char letter = a.letter; letter <= b.letter; ++letter) {
      seats.push_back(std::to_string(row) + letter);
    }
  }
  return seats;
}

std::vector<std::string> parse_seat_map(std::string_view text, std::string_view source) {
  std::vector<std::string> seats;
  std::map<std::string, int, std::less<>> line_of;
  int line_number = 0;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    line = common::trim_spaces(line);
    if (line.empty()) continue;
    const std::string where = std::string(source) + ":" + std::to_string(line_number) + ": ";
    if (const std::string problem = seat_problem(line); !problem.empty()) {
      throw PkiError(where + problem, ErrorKind::kBadInput);
    }
    const auto [it, inserted] = line_of.emplace(std::string(line), line_number);
    if (!inserted) {
      throw PkiError(
          where + "seat " + std::string(line) + " is already on line " + std::to_string(it->second),
          ErrorKind::kBadInput);
    }
    seats.emplace_back(line);
  }
  if (seats.empty()) throw PkiError(std::string(source) + ": no seats", ErrorKind::kBadInput);
  return seats;
}

std::vector<std::string> read_seat_map(const std::filesystem::path& file) {
  const std::optional<std::string> text = common::read_file(file.string());
  if (!text) throw PkiError(file.string() + ": cannot read the seat map");
  return parse_seat_map(*text, file.string());
}

}  // namespace pki
