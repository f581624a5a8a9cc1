#include "dds_outbox.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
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
// skipped (another seat's) or dropped with a warning saying what is wrong.
template <typename T, typename FromJson>
std::vector<T> entries(const json& list, const std::string& seat_id, FromJson from_json,
                       const Log& log, const std::string& dropped) {
  std::vector<T> out;
  for (const json& j : list) {
    T entry = from_json(j);
    if (entry.seat_id().to_string() != seat_id) continue;
    if (std::string why = proto::validate(entry); !why.empty()) {
      log(EventLevel::kWarn, "cabin", dropped + why);
      continue;
    }
    out.push_back(entry);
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
  try {
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("records")) {
      throw std::runtime_error("not an outbox document");
    }
    OutboxEntries out;
    out.records = entries<cabin::MaintenanceRecord>(doc.at("records"), seat_id, record_from_json,
                                                    log, "outbox record dropped: ");
    out.calibration_sets =
        entries<cabin::CalibrationSetMsg>(doc.value("calibration_sets", json::array()), seat_id,
                                          set_from_json, log, "outbox calibration set dropped: ");
    return out;
  } catch (const std::exception& error) {
    return std::string(error.what());
  }
}

void Outbox::load() {
  const std::optional<std::string> text = common::read_file(path_);
  if (!text) return;  // none yet
  std::variant<OutboxEntries, std::string> parsed = parse_outbox(*text, seat_id_, log_);
  if (auto* error = std::get_if<std::string>(&parsed)) {
    const std::string aside = path_ + ".bad";
    std::rename(path_.c_str(), aside.c_str());
    log_(EventLevel::kError, "cabin",
         path_ + ": unreadable outbox (" + *error + "), moved to " + aside);
    records_.clear();
    sets_.clear();
    return;
  }
  OutboxEntries& entries = std::get<OutboxEntries>(parsed);
  records_ = std::move(entries.records);
  sets_ = std::move(entries.calibration_sets);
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
