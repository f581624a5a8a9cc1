// The DDS link's durable outbox: the maintenance records and calibration sets the seat has sent
// and the hub has not acknowledged yet. Kept in a JSON file, rewritten (temporary file + rename)
// on every change, so that a record outlives an agent restart while the hub is down; the link
// re-publishes what it holds until the hub's MaintenanceAck / CalibrationAck names it.
//
//   dds_link::Outbox outbox(options.outbox_path, options.seat_id, log);
//   if (auto damage = outbox.load())    // at start: an unreadable file is kept aside
//     send(damage_record(*damage));     //   and reported to the hub as a finding
//   outbox.add(record);                 // saved before the caller publishes it
//   for (const auto& r : outbox.records()) writer.write(r);
//   outbox.acknowledge(ack);            // the hub has it (or refused it): dropped and saved
//
// File: {"seat_id": "12C", "records": [...], "calibration_sets": [...]}, each entry the sample's
// fields by name. A write that fails is logged once (until one succeeds again); the entries stay
// in memory and are still re-published.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "cabinPubSubTypes.h"
#include "common/files.hpp"
#include "dds_link_parts.hpp"

namespace seat_agent::dds_link {

// What load() found wrong with the file: the technician's lead to records that may be lost.
struct OutboxDamage {
  std::string what;         // "not an outbox document", "2 invalid entries dropped: ..."
  std::string kept_as;      // the damaged file moved aside, "<path>.bad-<ms>"; empty: not moved
  std::size_t dropped = 0;  // entries that could not be read (0: the whole file was unreadable)
};

// What an outbox file holds for one seat: its valid entries (another seat's are skipped), and
// what was wrong with each entry that could not be read (also logged through log).
struct OutboxEntries {
  std::vector<cabin::MaintenanceRecord> records;
  std::vector<cabin::CalibrationSetMsg> calibration_sets;
  std::vector<std::string> bad;
};
// The file's text parsed, or why it is not an outbox document at all. Pure: no file is touched.
std::variant<OutboxEntries, std::string> parse_outbox(std::string_view text,
                                                      const std::string& seat_id, const Log& log);

class Outbox {
 public:
  Outbox(std::string path, std::string seat_id, Log log);

  // Reads the file; none yet is an empty outbox. Entries for another seat are skipped. A file
  // that cannot be parsed, or has invalid entries, is kept aside as "<path>.bad-<now_ms>" (never
  // overwritten: each damage keeps its own copy), what could be read is kept, and the damage is
  // returned so the seat can report it.
  std::optional<OutboxDamage> load(std::int64_t now_ms);
  // Synced to disk before it returns (and so before the record is published): a record the
  // seat made survives a power cut until the hub acknowledges it.
  void add(const cabin::MaintenanceRecord& record);
  void add(const cabin::CalibrationSetMsg& set);
  // Drops the named entry and logs what the hub did with it; a repeated ack does nothing.
  void acknowledge(const cabin::MaintenanceAck& ack);
  void acknowledge(const cabin::CalibrationAck& ack);

  const std::vector<cabin::MaintenanceRecord>& records() const { return records_; }
  const std::vector<cabin::CalibrationSetMsg>& calibration_sets() const { return sets_; }
  const std::string& path() const { return path_; }

 private:
  void save(common::Sync sync);

  std::string path_;
  std::string seat_id_;
  Log log_;
  std::vector<cabin::MaintenanceRecord> records_;
  std::vector<cabin::CalibrationSetMsg> sets_;
  bool error_logged_ = false;
};

}  // namespace seat_agent::dds_link
