#include "fleet/profiles_json.hpp"

#include <nlohmann/json.hpp>

namespace fleet {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxPassengerIdBytes = 128;

}  // namespace

std::string profiles_to_json(const ManifestProfiles& m) {
  json profiles = json::array();
  for (const MergedProfile& p : m.profiles) {
    profiles.push_back({{"passenger_id", p.passenger_id},
                        {"flights", p.flights},
                        {"time_in_auto_ms", p.time_in_auto_ms},
                        {"has_learned", p.has_learned},
                        {"air_spring_kpa", p.air_spring_kpa},
                        {"last_recorded_ms", p.last_recorded_ms},
                        {"last_seat_id", p.last_seat_id}});
  }
  return json{{"format", kProfilesFormat}, {"profiles", profiles}, {"unknown", m.unknown}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

Result<ManifestProfiles> profiles_from_json(std::string_view text) {
  const json root = json::parse(text, nullptr, false);
  if (!root.is_object() || root.value("format", "") != kProfilesFormat) {
    return Error{ErrorCode::kInvalidArgument,
                 "profiles: not a JSON object with \"format\": \"fleet-profiles\""};
  }
  try {
    ManifestProfiles m;
    for (const json& p : root.at("profiles")) {
      MergedProfile out;
      out.passenger_id = p.at("passenger_id").get<std::string>();
      out.flights = p.at("flights").get<std::size_t>();
      out.time_in_auto_ms = p.at("time_in_auto_ms").get<std::int64_t>();
      out.has_learned = p.at("has_learned").get<bool>();
      out.air_spring_kpa = p.at("air_spring_kpa").get<std::array<double, 2>>();
      out.last_recorded_ms = p.at("last_recorded_ms").get<TimeMs>();
      out.last_seat_id = p.at("last_seat_id").get<std::string>();
      m.profiles.push_back(std::move(out));
    }
    m.unknown = root.at("unknown").get<std::vector<std::string>>();
    return m;
  } catch (const json::exception& e) {
    return Error{ErrorCode::kInvalidArgument, std::string("profiles: ") + e.what()};
  }
}

Result<std::vector<std::string>> parse_manifest(std::string_view text) {
  std::vector<std::string> ids;
  std::size_t line_number = 0;
  while (!text.empty()) {
    ++line_number;
    const auto end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) {
      line.remove_suffix(1);
    }
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (line.empty()) continue;
    bool ok = line.size() <= kMaxPassengerIdBytes;
    for (char c : line) ok = ok && c > ' ' && c < 127 && c != ',';
    if (!ok) {
      return Error{ErrorCode::kInvalidArgument,
                   "manifest line " + std::to_string(line_number) +
                       ": a passenger id is 1..128 printable ASCII characters without spaces "
                       "or ','"};
    }
    ids.emplace_back(line);
  }
  return ids;
}

namespace {

bool unreserved(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '.' || c == '_' || c == '~';
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::string profiles_target(const std::vector<std::string>& passenger_ids) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string target = "/v1/profiles?passengers=";
  for (std::size_t i = 0; i < passenger_ids.size(); ++i) {
    if (i > 0) target += ',';
    for (char c : passenger_ids[i]) {
      if (unreserved(c)) {
        target += c;
      } else {
        const auto byte = static_cast<unsigned char>(c);
        target += '%';
        target += kHex[byte >> 4];
        target += kHex[byte & 0xF];
      }
    }
  }
  return target;
}

Result<std::vector<std::string>> passengers_from_target(std::string_view target) {
  constexpr std::string_view kKey = "passengers=";
  const auto query = target.find('?');
  const auto at = query == std::string_view::npos ? query : target.find(kKey, query);
  if (at == std::string_view::npos || (target[at - 1] != '?' && target[at - 1] != '&')) {
    return Error{ErrorCode::kInvalidArgument, "profiles: no passengers= in the query"};
  }
  std::string_view list = target.substr(at + kKey.size());
  list = list.substr(0, list.find('&'));
  std::vector<std::string> ids(1);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const char c = list[i];
    if (c == ',') {
      ids.emplace_back();
    } else if (c == '%') {
      if (i + 2 >= list.size()) {
        return Error{ErrorCode::kInvalidArgument, "profiles: a '%' escape cut short"};
      }
      const int hi = hex_value(list[i + 1]);
      const int lo = hex_value(list[i + 2]);
      if (hi < 0 || lo < 0) {
        return Error{ErrorCode::kInvalidArgument, "profiles: a malformed '%' escape"};
      }
      ids.back() += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      ids.back() += c;
    }
  }
  std::erase_if(ids, [](const std::string& id) { return id.empty(); });
  return ids;
}

}  // namespace fleet
