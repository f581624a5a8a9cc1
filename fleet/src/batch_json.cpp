#include "fleet/batch_json.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "common/json_fields.hpp"

namespace fleet {

namespace {

using nlohmann::json;

// Thrown by common::json_field inside this file only; batch_from_json turns it into an Error.
struct WireError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <typename T>
T field(const json& object, const char* key, const std::string& where) {
  return common::json_field<T, WireError>(object, key, where);
}

std::optional<std::string> optional_text(const json& object, const char* key,
                                         const std::string& where) {
  if (object.is_object() && object.contains(key) && object.at(key).is_null()) return std::nullopt;
  return field<std::string>(object, key, where);
}

json optional_json(const std::optional<std::string>& text) {
  return text ? json(*text) : json(nullptr);
}

// The array `key` of `root`, each element given to `read` with its place ("records[3]").
template <typename Item, typename Read>
std::vector<Item> read_items(const json& root, const char* key, Read read) {
  std::vector<Item> items;
  if (!root.contains(key)) return items;  // an empty kind may be left out
  const json& array = root.at(key);
  if (!array.is_array()) {
    common::json_fail<WireError>("batch", std::string("field '") + key + "' is not an array");
  }
  items.reserve(array.size());
  for (std::size_t i = 0; i < array.size(); ++i) {
    items.push_back(read(array[i], std::string("batch: ") + key + "[" + std::to_string(i) + "]"));
  }
  return items;
}

json document(std::string_view text, std::string_view format, const char* origin) {
  return common::json_document<WireError>(text, origin, std::string(format));
}

}  // namespace

std::string batch_to_json(const Batch& batch) {
  json root = {
      {"format", kBatchFormat}, {"aircraft_id", batch.aircraft_id}, {"batch_seq", batch.batch_seq}};
  json& records = root["records"] = json::array();
  for (const auto& r : batch.records) {
    records.push_back({{"record_id", r.record_id},
                       {"seat_id", r.seat_id},
                       {"kind", r.kind},
                       {"started_ms", r.started_ms},
                       {"finished_ms", r.finished_ms},
                       {"passed", r.passed},
                       {"summary", r.summary},
                       {"details_json", r.details_json},
                       {"duration_ms", r.duration_ms}});
  }
  json& sets = root["calibration_sets"] = json::array();
  for (const auto& s : batch.calibration_sets) {
    sets.push_back({{"set_id", s.set_id},
                    {"seat_id", s.seat_id},
                    {"cabin_version", s.cabin_version},
                    {"format_version", s.format_version},
                    {"mat_name", s.mat_name},
                    {"created_ms", s.created_ms},
                    {"calibration_json", s.calibration_json}});
  }
  json& findings = root["findings"] = json::array();
  for (const auto& f : batch.findings) {
    findings.push_back({{"finding_id", f.finding_id},
                        {"seat_id", optional_json(f.seat_id)},
                        {"time_ms", f.time_ms},
                        {"code", f.code},
                        {"detail", f.detail}});
  }
  json& audit = root["audit_rows"] = json::array();
  for (const auto& a : batch.audit_rows) {
    audit.push_back({{"cabin_audit_id", a.cabin_audit_id},
                     {"time_ms", a.time_ms},
                     {"actor", a.actor},
                     {"kind", a.kind},
                     {"seat_id", optional_json(a.seat_id)},
                     {"detail", a.detail}});
  }
  json& contributions = root["contributions"] = json::array();
  for (const auto& c : batch.contributions) {
    contributions.push_back({{"passenger_id", c.passenger_id},
                             {"flight_id", c.flight_id},
                             {"seat_id", c.seat_id},
                             {"air_spring_kpa", c.air_spring_kpa},
                             {"time_in_auto_ms", c.time_in_auto_ms},
                             {"recorded_ms", c.recorded_ms}});
  }
  json& installations = root["installations"] = json::array();
  for (const auto& i : batch.installations) {
    installations.push_back({{"installation_id", i.installation_id},
                             {"unit_serial", i.unit_serial},
                             {"seat_id", i.seat_id},
                             {"from_ms", i.from_ms}});
  }
  json& removals = root["removals"] = json::array();
  for (const auto& r : batch.removals) {
    removals.push_back({{"installation_id", r.installation_id}, {"to_ms", r.to_ms}});
  }
  // Text the cabin stored that is not UTF-8 travels as U+FFFD instead of stopping the sync;
  // the ground then sees other content, a conflict kept for review.
  return root.dump(-1, ' ', false, json::error_handler_t::replace);
}

Result<Batch> batch_from_json(std::string_view text) {
  try {
    const json root = document(text, kBatchFormat, "batch");
    Batch batch;
    batch.aircraft_id = field<std::string>(root, "aircraft_id", "batch");
    batch.batch_seq = field<std::int64_t>(root, "batch_seq", "batch");
    batch.records =
        read_items<MaintenanceRecord>(root, "records", [](const json& o, const std::string& w) {
          return MaintenanceRecord{.record_id = field<std::string>(o, "record_id", w),
                                   .seat_id = field<std::string>(o, "seat_id", w),
                                   .kind = field<std::string>(o, "kind", w),
                                   .started_ms = field<TimeMs>(o, "started_ms", w),
                                   .finished_ms = field<TimeMs>(o, "finished_ms", w),
                                   .passed = field<bool>(o, "passed", w),
                                   .summary = field<std::string>(o, "summary", w),
                                   .details_json = field<std::string>(o, "details_json", w),
                                   .duration_ms = field<std::int64_t>(o, "duration_ms", w)};
        });
    batch.calibration_sets = read_items<CalibrationSet>(
        root, "calibration_sets", [](const json& o, const std::string& w) {
          return CalibrationSet{.set_id = field<std::string>(o, "set_id", w),
                                .seat_id = field<std::string>(o, "seat_id", w),
                                .cabin_version = field<int>(o, "cabin_version", w),
                                .format_version = field<int>(o, "format_version", w),
                                .mat_name = field<std::string>(o, "mat_name", w),
                                .created_ms = field<TimeMs>(o, "created_ms", w),
                                .calibration_json = field<std::string>(o, "calibration_json", w)};
        });
    batch.findings = read_items<Finding>(root, "findings", [](const json& o, const std::string& w) {
      return Finding{.finding_id = field<std::string>(o, "finding_id", w),
                     .seat_id = optional_text(o, "seat_id", w),
                     .time_ms = field<TimeMs>(o, "time_ms", w),
                     .code = field<std::string>(o, "code", w),
                     .detail = field<std::string>(o, "detail", w)};
    });
    batch.audit_rows =
        read_items<AuditRow>(root, "audit_rows", [](const json& o, const std::string& w) {
          return AuditRow{.cabin_audit_id = field<std::int64_t>(o, "cabin_audit_id", w),
                          .time_ms = field<TimeMs>(o, "time_ms", w),
                          .actor = field<std::string>(o, "actor", w),
                          .kind = field<std::string>(o, "kind", w),
                          .seat_id = optional_text(o, "seat_id", w),
                          .detail = field<std::string>(o, "detail", w)};
        });
    batch.contributions = read_items<ProfileContribution>(
        root, "contributions", [](const json& o, const std::string& w) {
          return ProfileContribution{
              .passenger_id = field<std::string>(o, "passenger_id", w),
              .flight_id = field<std::string>(o, "flight_id", w),
              .seat_id = field<std::string>(o, "seat_id", w),
              .air_spring_kpa = field<std::array<double, 2>>(o, "air_spring_kpa", w),
              .time_in_auto_ms = field<std::int64_t>(o, "time_in_auto_ms", w),
              .recorded_ms = field<TimeMs>(o, "recorded_ms", w)};
        });
    batch.installations =
        read_items<Installation>(root, "installations", [](const json& o, const std::string& w) {
          return Installation{.installation_id = field<std::string>(o, "installation_id", w),
                              .unit_serial = field<std::string>(o, "unit_serial", w),
                              .seat_id = field<std::string>(o, "seat_id", w),
                              .from_ms = field<TimeMs>(o, "from_ms", w)};
        });
    batch.removals = read_items<Removal>(root, "removals", [](const json& o, const std::string& w) {
      return Removal{.installation_id = field<std::string>(o, "installation_id", w),
                     .to_ms = field<TimeMs>(o, "to_ms", w)};
    });
    return batch;
  } catch (const WireError& e) {
    return Error{ErrorCode::kInvalidArgument, e.what()};
  }
}

std::string reply_to_json(const BatchReply& reply) {
  return json{{"format", kReplyFormat},
              {"aircraft_id", reply.aircraft_id},
              {"batch_seq", reply.batch_seq},
              {"inserted", reply.counts.inserted},
              {"duplicates", reply.counts.duplicates},
              {"conflicts", reply.counts.conflicts},
              {"batch_was_new", reply.batch_was_new},
              {"confirmed_seq", reply.confirmed_seq}}
      .dump();
}

Result<BatchReply> reply_from_json(std::string_view text) {
  try {
    const json root = document(text, kReplyFormat, "reply");
    const std::string w = "reply";
    return BatchReply{.aircraft_id = field<std::string>(root, "aircraft_id", w),
                      .batch_seq = field<std::int64_t>(root, "batch_seq", w),
                      .counts = {.inserted = field<std::size_t>(root, "inserted", w),
                                 .duplicates = field<std::size_t>(root, "duplicates", w),
                                 .conflicts = field<std::size_t>(root, "conflicts", w)},
                      .batch_was_new = field<bool>(root, "batch_was_new", w),
                      .confirmed_seq = field<std::int64_t>(root, "confirmed_seq", w)};
  } catch (const WireError& e) {
    return Error{ErrorCode::kInvalidArgument, e.what()};
  }
}

}  // namespace fleet
