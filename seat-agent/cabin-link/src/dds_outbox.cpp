#include "dds_outbox.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/files.hpp"
#include "proto/validate.hpp"

namespace seat_agent::dds_link {
using nlohmann::json;

namespace {

json record_to_json(const cabin::MaintenanceRecord& r) {
  return {{"seat_id", r.seat_id().to_string()},
          {"record_id", r.record_id().to_string()},
          {"kind", static_cast<int>(r.kind())},
          {"started_ms", r.started_ms()},
          {"finished_ms", r.finished_ms()},
          {"duration_ms", r.duration_ms()},
          {"passed", r.passed()},
          {"summary", r.summary().to_string()},
          {"details_json", r.details_json().to_string()}};
}

cabin::MaintenanceRecord record_from_json(const json& j) {
  cabin::MaintenanceRecord r;
  r.seat_id(j.at("seat_id").get<std::string>());
  r.record_id(j.at("record_id").get<std::string>());
  r.kind(static_cast<cabin::MaintenanceKind>(j.at("kind").get<int>()));
  r.started_ms(j.at("started_ms").get<std::int64_t>());
  r.finished_ms(j.at("finished_ms").get<std::int64_t>());
  r.duration_ms(j.at("duration_ms").get<std::uint32_t>());
  r.passed(j.at("passed").get<bool>());
  r.summary(j.at("summary").get<std::string>());
  r.details_json(j.at("details_json").get<std::string>());
  return r;
}

json set_to_json(const cabin::CalibrationSetMsg& m) {
  return {{"seat_id", m.seat_id().to_string()},
          {"set_id", m.set_id().to_string()},
          {"record_id", m.record_id().to_string()},
          {"format_version", m.format_version()},
          {"mat_name", m.mat_name().to_string()},
          {"created_ms", m.created_ms()},
          {"calibration_json", m.calibration_json().to_string()}};
}

cabin::CalibrationSetMsg set_from_json(const json& j) {
  cabin::CalibrationSetMsg m;
  m.seat_id(j.at("seat_id").get<std::string>());
  m.set_id(j.at("set_id").get<std::string>());
  m.record_id(j.at("record_id").get<std::string>());
  m.format_version(j.at("format_version").get<std::uint16_t>());
  m.mat_name(j.at("mat_name").get<std::string>());
  m.created_ms(j.at("created_ms").get<std::int64_t>());
  m.calibration_json(j.at("calibration_json").get<std::string>());
  return m;
}

// The entries of one list of the document that are this seat's and valid; the others are
// skipped (another seat's) or counted in `bad` with what is wrong (one line each in the log).
template <typename T, typename FromJson>
std::vector<T> entries(const json& list, const std::string& seat_id, FromJson from_json,
                       const Log& log, const std::string& dropped, std::vector<std::string>& bad) {
  std::vector<T> out;
  if (!list.is_array()) {
    bad.push_back(dropped + "not a list");
    return out;
  }
  for (const json& j : list) {
    std::string why;
    try {
      T entry = from_json(j);
      if (entry.seat_id().to_string() != seat_id) continue;
      why = proto::validate(entry);
      if (why.empty()) {
        out.push_back(std::move(entry));
        continue;
      }
    } catch (const json::exception& error) {
      why = error.what();
    }
    log(EventLevel::kWarn, "cabin", dropped + why);
    bad.push_back(dropped + why);
  }
  return out;
}

// Drops the entry whose id() is id; false if there is none (a repeated ack).
template <typename T, typename Id>
bool erase_entry(std::vector<T>& list, const std::string& id, Id entry_id) {
  const auto it =
      std::find_if(list.begin(), list.end(), [&](const T& entry) { return entry_id(entry) == id; });
  if (it == list.end()) return false;
  list.erase(it);
  return true;
}

}  // namespace

Outbox::Outbox(std::string path, std::string seat_id, Log log)
    : path_(std::move(path)), seat_id_(std::move(seat_id)), log_(std::move(log)) {}

std::variant<OutboxEntries, std::string> parse_outbox(std::string_view text,
                                                      const std::string& seat_id, const Log& log) {
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("records")) {
    return std::string("not an outbox document");
  }
  OutboxEntries out;
  out.records = entries<cabin::MaintenanceRecord>(doc.at("records"), seat_id, record_from_json, log,
                                                  "outbox record dropped: ", out.bad);
  out.calibration_sets = entries<cabin::CalibrationSetMsg>(
      doc.value("calibration_sets", json::array()), seat_id, set_from_json, log,
      "outbox calibration set dropped: ", out.bad);
  return out;
}

std::optional<OutboxDamage> Outbox::load(std::int64_t now_ms) {
  records_.clear();
  sets_.clear();
  // The state directory (/var/lib/seat-agent by default) is made on first start, for the
  // service's user only; one that cannot be made leaves the records in memory (logged on save).
  const std::filesystem::path dir = std::filesystem::path(path_).parent_path();
  if (std::error_code ec; !dir.empty() && !std::filesystem::exists(dir, ec)) {
    if (std::filesystem::create_directories(dir, ec)) {
      std::filesystem::permissions(dir,
                                   std::filesystem::perms::owner_all |
                                       std::filesystem::perms::group_read |
                                       std::filesystem::perms::group_exec,
                                   ec);
      log_(EventLevel::kInfo, "cabin", "made the outbox's directory " + dir.string());
    }
  }
  const std::optional<std::string> text = common::read_file(path_);
  if (!text) return std::nullopt;  // none yet
  OutboxDamage damage;
  std::variant<OutboxEntries, std::string> parsed = parse_outbox(*text, seat_id_, log_);
  if (auto* error = std::get_if<std::string>(&parsed)) {
    damage.what = *error;
  } else {
    OutboxEntries& read = std::get<OutboxEntries>(parsed);
    records_ = std::move(read.records);
    sets_ = std::move(read.calibration_sets);
    if (read.bad.empty()) return std::nullopt;
    damage.dropped = read.bad.size();
    damage.what =
        std::to_string(read.bad.size()) + " unreadable entries dropped, the first: " + read.bad[0];
  }
  const std::string aside = path_ + ".bad-" + std::to_string(now_ms);
  if (std::rename(path_.c_str(), aside.c_str()) == 0) damage.kept_as = aside;
  log_(EventLevel::kError, "cabin",
       path_ + ": damaged outbox (" + damage.what + "), " +
           (damage.kept_as.empty() ? "could not be moved aside" : "kept as " + aside) + "; " +
           std::to_string(records_.size() + sets_.size()) + " entries read");
  if (!records_.empty() || !sets_.empty()) save(common::Sync::kYes);  // what was read, anew
  return damage;
}

void Outbox::add(const cabin::MaintenanceRecord& record) {
  records_.push_back(record);
  save(common::Sync::kYes);
}

void Outbox::add(const cabin::CalibrationSetMsg& set) {
  sets_.push_back(set);
  save(common::Sync::kYes);
}

void Outbox::acknowledge(const cabin::MaintenanceAck& ack) {
  const std::string id = ack.record_id().to_string();
  if (!erase_entry(records_, id, [](const auto& r) { return r.record_id().to_string(); })) return;
  save(common::Sync::kNo);  // lost at a power cut: one resend, which the hub stores once
  if (ack.stored()) {
    log_(EventLevel::kInfo, "cabin", "record " + id + " stored by the hub");
  } else {
    log_(EventLevel::kWarn, "cabin",
         "record " + id + " refused by the hub: " + ack.message().to_string());
  }
}

void Outbox::acknowledge(const cabin::CalibrationAck& ack) {
  const std::string id = ack.set_id().to_string();
  if (!erase_entry(sets_, id, [](const auto& c) { return c.set_id().to_string(); })) return;
  save(common::Sync::kNo);
  if (ack.stored()) {
    log_(
        EventLevel::kInfo, "cabin",
        "calibration set " + id + " stored by the hub as version " + std::to_string(ack.version()));
  } else {
    log_(EventLevel::kWarn, "cabin",
         "calibration set " + id + " refused by the hub: " + ack.message().to_string());
  }
}

void Outbox::save(common::Sync sync) {
  json records = json::array();
  for (const auto& r : records_) records.push_back(record_to_json(r));
  json sets = json::array();
  for (const auto& c : sets_) sets.push_back(set_to_json(c));
  const json doc = {{"seat_id", seat_id_}, {"records", records}, {"calibration_sets", sets}};
  const std::optional<std::string> error = common::write_file_atomically(
      path_, doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n", sync);
  if (error && !error_logged_) {
    error_logged_ = true;
    log_(EventLevel::kError, "cabin",
         path_ + ": cannot write the outbox; records are kept in memory only");
  }
  if (!error) error_logged_ = false;
}

}  // namespace seat_agent::dds_link
