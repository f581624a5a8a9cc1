#include "fleet/content.hpp"

#include <openssl/evp.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "common/hex.hpp"

namespace fleet {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxIdBytes = 128;
constexpr std::size_t kMaxAircraftIdBytes = 16;
constexpr std::size_t kMaxIdentifierBytes = 32;
// Air-spring gauge pressure: the seat's springs work far below this; anything above is a bug.
constexpr double kMaxAirSpringKpa = 200.0;

constexpr std::array kRecordKinds = {"precondition", "normalize", "recalibrate",
                                     "zero_check",   "fault",     "finding"};

Error invalid(const std::string& what, const std::string& why) {
  return Error{ErrorCode::kInvalidArgument, what + ": " + why};
}

// Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on "\"" + text + "\"".
std::string in_quotes(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  out += text;
  out += '"';
  return out;
}

Status validate_identifier(std::string_view text, std::string_view field, const std::string& what) {
  bool ok = !text.empty() && text.size() <= kMaxIdentifierBytes;
  for (char c : text) ok = ok && ((c >= 'a' && c <= 'z') || c == '_');
  if (!ok) {
    return invalid(what, std::string(field) + " " + in_quotes(text) + " must be 1.." +
                             std::to_string(kMaxIdentifierBytes) + " of a..z and _");
  }
  return {};
}

Status with_what(const Status& s, const std::string& what) {
  if (s.ok()) return s;
  return Error{s.code(), what + ": " + s.error().message};
}

Status validate_optional_seat(const std::optional<std::string>& seat, const std::string& what) {
  return seat ? with_what(validate_seat_id(*seat), what) : Status{};
}

Result<json> parse_json_field(const std::string& text, std::string_view field,
                              const std::string& what) {
  try {
    return json::parse(text);
  } catch (const json::exception& error) {
    return invalid(what, std::string(field) + " is not JSON: " + error.what());
  }
}

json optional_text(const std::optional<std::string>& text) {
  return text ? json(*text) : json(nullptr);
}

ContentItem make_item(ItemKind kind, std::string key, const json& content) {
  ContentItem item{kind, std::move(key), content.dump(), {}};
  item.sha256 = sha256_hex(item.content);
  return item;
}

Result<ContentItem> record_item(const std::string& aircraft, const MaintenanceRecord& r) {
  const std::string what = "record " + in_quotes(r.record_id);
  if (Status s = validate_item_id(r.record_id, "record_id"); !s.ok()) return with_what(s, what);
  if (Status s = validate_seat_id(r.seat_id); !s.ok()) return with_what(s, what);
  bool known_kind = false;
  for (const char* kind : kRecordKinds) known_kind = known_kind || r.kind == kind;
  if (!known_kind) {
    return invalid(what, "kind " + in_quotes(r.kind) +
                             " is not precondition, normalize, recalibrate, zero_check, fault or "
                             "finding");
  }
  if (r.finished_ms < r.started_ms) {
    return invalid(what, "finished_ms " + std::to_string(r.finished_ms) + " is before started_ms " +
                             std::to_string(r.started_ms));
  }
  if (r.duration_ms < 0) return invalid(what, "duration_ms is negative");
  Result<json> details = parse_json_field(r.details_json, "details_json", what);
  if (!details.ok()) return details.error();
  const json content = {{"aircraft_id", aircraft},    {"record_id", r.record_id},
                        {"seat_id", r.seat_id},       {"kind", r.kind},
                        {"started_ms", r.started_ms}, {"finished_ms", r.finished_ms},
                        {"passed", r.passed},         {"summary", r.summary},
                        {"details", *details},        {"duration_ms", r.duration_ms}};
  return make_item(ItemKind::kRecord, r.record_id, content);
}

Result<ContentItem> calibration_item(const std::string& aircraft, const CalibrationSet& c) {
  const std::string what = "calibration set " + in_quotes(c.set_id);
  if (Status s = validate_item_id(c.set_id, "set_id"); !s.ok()) return with_what(s, what);
  if (Status s = validate_seat_id(c.seat_id); !s.ok()) return with_what(s, what);
  if (c.cabin_version < 1) return invalid(what, "cabin_version must be 1 or more");
  if (c.format_version < 1) return invalid(what, "format_version must be 1 or more");
  Result<json> blob = parse_json_field(c.calibration_json, "calibration_json", what);
  if (!blob.ok()) return blob.error();
  const json content = {{"aircraft_id", aircraft},
                        {"set_id", c.set_id},
                        {"seat_id", c.seat_id},
                        {"cabin_version", c.cabin_version},
                        {"format_version", c.format_version},
                        {"mat_name", c.mat_name},
                        {"created_ms", c.created_ms},
                        {"calibration", *blob}};
  return make_item(ItemKind::kCalibrationSet, c.set_id, content);
}

Result<ContentItem> finding_item(const std::string& aircraft, const Finding& f) {
  const std::string what = "finding " + in_quotes(f.finding_id);
  if (Status s = validate_item_id(f.finding_id, "finding_id"); !s.ok()) return with_what(s, what);
  if (Status s = validate_optional_seat(f.seat_id, what); !s.ok()) return s;
  if (Status s = validate_identifier(f.code, "code", what); !s.ok()) return s;
  const json content = {{"aircraft_id", aircraft},
                        {"finding_id", f.finding_id},
                        {"seat_id", optional_text(f.seat_id)},
                        {"time_ms", f.time_ms},
                        {"code", f.code},
                        {"detail", f.detail}};
  return make_item(ItemKind::kFinding, f.finding_id, content);
}

Result<ContentItem> audit_item(const std::string& aircraft, const AuditRow& a) {
  const std::string what = "audit row " + std::to_string(a.cabin_audit_id);
  if (a.cabin_audit_id < 1) return invalid(what, "cabin_audit_id must be 1 or more");
  if (Status s = validate_item_id(a.actor, "actor"); !s.ok()) return with_what(s, what);
  if (Status s = validate_identifier(a.kind, "kind", what); !s.ok()) return s;
  if (Status s = validate_optional_seat(a.seat_id, what); !s.ok()) return s;
  const json content = {{"aircraft_id", aircraft}, {"cabin_audit_id", a.cabin_audit_id},
                        {"time_ms", a.time_ms},    {"actor", a.actor},
                        {"kind", a.kind},          {"seat_id", optional_text(a.seat_id)},
                        {"detail", a.detail}};
  return make_item(ItemKind::kAuditRow, json::array({aircraft, a.cabin_audit_id}).dump(), content);
}

Result<ContentItem> contribution_item(const std::string& aircraft, const ProfileContribution& p) {
  const std::string what =
      "contribution of " + in_quotes(p.passenger_id) + " on " + in_quotes(p.flight_id);
  if (Status s = validate_item_id(p.passenger_id, "passenger_id"); !s.ok()) {
    return with_what(s, what);
  }
  if (Status s = validate_item_id(p.flight_id, "flight_id"); !s.ok()) return with_what(s, what);
  if (Status s = validate_seat_id(p.seat_id); !s.ok()) return with_what(s, what);
  for (double kpa : p.air_spring_kpa) {
    if (!std::isfinite(kpa) || kpa < 0.0 || kpa > kMaxAirSpringKpa) {
      return invalid(what, "air-spring pressure " + std::to_string(kpa) + " kPa is not 0.." +
                               std::to_string(kMaxAirSpringKpa));
    }
  }
  if (p.time_in_auto_ms < 0) return invalid(what, "time_in_auto_ms is negative");
  const json content = {{"aircraft_id", aircraft},
                        {"passenger_id", p.passenger_id},
                        {"flight_id", p.flight_id},
                        {"seat_id", p.seat_id},
                        {"lower_kpa", p.air_spring_kpa[0]},
                        {"upper_kpa", p.air_spring_kpa[1]},
                        {"time_in_auto_ms", p.time_in_auto_ms},
                        {"recorded_ms", p.recorded_ms}};
  return make_item(ItemKind::kContribution, json::array({p.passenger_id, p.flight_id}).dump(),
                   content);
}

Result<ContentItem> installation_item(const std::string& aircraft, const Installation& i) {
  const std::string what = "installation " + in_quotes(i.installation_id);
  if (Status s = validate_item_id(i.installation_id, "installation_id"); !s.ok()) {
    return with_what(s, what);
  }
  if (Status s = validate_item_id(i.unit_serial, "unit_serial"); !s.ok()) return with_what(s, what);
  if (Status s = validate_seat_id(i.seat_id); !s.ok()) return with_what(s, what);
  const json content = {{"aircraft_id", aircraft},
                        {"installation_id", i.installation_id},
                        {"unit_serial", i.unit_serial},
                        {"seat_id", i.seat_id},
                        {"from_ms", i.from_ms}};
  return make_item(ItemKind::kInstallation, i.installation_id, content);
}

Result<ContentItem> removal_item(const std::string& aircraft, const Removal& r) {
  const std::string what = "removal of " + in_quotes(r.installation_id);
  if (Status s = validate_item_id(r.installation_id, "installation_id"); !s.ok()) {
    return with_what(s, what);
  }
  const json content = {
      {"aircraft_id", aircraft}, {"installation_id", r.installation_id}, {"to_ms", r.to_ms}};
  return make_item(ItemKind::kRemoval, r.installation_id, content);
}

template <typename T, typename Make>
Status append_items(const std::string& aircraft, const std::vector<T>& in, Make make,
                    std::vector<ContentItem>& out) {
  for (const T& value : in) {
    Result<ContentItem> item = make(aircraft, value);
    if (!item.ok()) return item.status();
    out.push_back(std::move(*item));
  }
  return {};
}

}  // namespace

std::string_view to_string(ItemKind kind) {
  switch (kind) {
    case ItemKind::kRecord:
      return "record";
    case ItemKind::kCalibrationSet:
      return "calibration_set";
    case ItemKind::kFinding:
      return "finding";
    case ItemKind::kAuditRow:
      return "audit_row";
    case ItemKind::kContribution:
      return "contribution";
    case ItemKind::kInstallation:
      return "installation";
    case ItemKind::kRemoval:
      return "removal";
  }
  return "unknown";
}

Result<ItemKind> parse_item_kind(std::string_view text) {
  for (int i = 0; i < kItemKindCount; ++i) {
    const auto kind = static_cast<ItemKind>(i);
    if (text == to_string(kind)) return kind;
  }
  return Error{ErrorCode::kInvalidArgument, "item kind " + in_quotes(text) + " is not known"};
}

std::string sha256_hex(std::string_view bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int size = 0;
  // EVP_Digest fails only when OpenSSL cannot allocate; the empty hash then never equals a
  // stored one, so the item shows up as a conflict instead of passing silently.
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1) {
    return {};
  }
  return common::to_hex(std::string_view(reinterpret_cast<const char*>(digest.data()),
                                         static_cast<std::size_t>(size)));
}

Status validate_aircraft_id(std::string_view aircraft_id) {
  bool ok = !aircraft_id.empty() && aircraft_id.size() <= kMaxAircraftIdBytes;
  for (char c : aircraft_id)
    ok = ok && ((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-');
  if (!ok) {
    return Error{ErrorCode::kInvalidArgument,
                 "aircraft id " + in_quotes(aircraft_id) +
                     ": expected 1..16 of A-Z, 0-9 and '-' (the registration, e.g. C-GSEA)"};
  }
  return {};
}

Status validate_seat_id(std::string_view seat_id) {
  const auto bad = [&](std::string_view why) {
    return Error{ErrorCode::kInvalidArgument,
                 "seat id " + in_quotes(seat_id) + ": " + std::string(why) +
                     " (expected a row 1..999 and a letter A..K, e.g. 12C)"};
  };
  if (seat_id.size() < 2 || seat_id.size() > 4) return bad("wrong length");
  const char letter = seat_id.back();
  if (letter < 'A' || letter > 'K') return bad("the last character must be a letter A..K");
  const std::string_view row = seat_id.substr(0, seat_id.size() - 1);
  for (char c : row) {
    if (c < '0' || c > '9') return bad("the row must be digits");
  }
  if (row.front() == '0') return bad("the row must not start with 0");
  return {};
}

Status validate_item_id(std::string_view id, std::string_view field) {
  if (id.empty() || id.size() > kMaxIdBytes) {
    return Error{ErrorCode::kInvalidArgument, std::string(field) + " must be 1.." +
                                                  std::to_string(kMaxIdBytes) + " bytes, got " +
                                                  std::to_string(id.size())};
  }
  return {};
}

Result<std::vector<ContentItem>> canonical_items(const Batch& batch) {
  if (Status s = validate_aircraft_id(batch.aircraft_id); !s.ok()) return s;
  if (batch.batch_seq < 1) {
    return Error{ErrorCode::kInvalidArgument, "batch " + std::to_string(batch.batch_seq) + " of " +
                                                  batch.aircraft_id + ": batch_seq counts from 1"};
  }
  const std::string& a = batch.aircraft_id;
  std::vector<ContentItem> out;
  out.reserve(batch.item_count());
  // Kind by kind, stopping at the first bad item.
  Status s = append_items(a, batch.records, record_item, out);
  if (s.ok()) s = append_items(a, batch.calibration_sets, calibration_item, out);
  if (s.ok()) s = append_items(a, batch.findings, finding_item, out);
  if (s.ok()) s = append_items(a, batch.audit_rows, audit_item, out);
  if (s.ok()) s = append_items(a, batch.contributions, contribution_item, out);
  if (s.ok()) s = append_items(a, batch.installations, installation_item, out);
  if (s.ok()) s = append_items(a, batch.removals, removal_item, out);
  if (!s.ok()) return s;
  return out;
}

}  // namespace fleet
