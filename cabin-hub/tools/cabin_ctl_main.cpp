// cabin-ctl: the crew's and technicians' command line for the cabin hub (docs/cabin-hub.md).
//
//   cabin-ctl status                         # the cabin as a seat map
//   cabin-ctl phase takeoff
//   cabin-ctl lockout on --reason turbulence
//   cabin-ctl assign 12C --passenger p-7f3a
//   cabin-ctl erase p-7f3a                   # the passenger's profile, on the ground's request
//   cabin-ctl manifest next-flight.txt       # the next flight's passengers (gate-sync reads it)
//   cabin-ctl maintain 12C recalibrate
//   cabin-ctl history 12C --since 2026-03-01 --kind recalibrate --json
//   cabin-ctl due --older-than 90d --csv
//   cabin-ctl calibration 12C [--version 3]  # the seat's calibration-set versions, or one set
//   cabin-ctl units [--unit SU-2231-0457]    # the seat unit at each seat, or one unit's moves
//
// Requests go to the hub over its control socket (JSON Lines); history, due, audit,
// calibration and units read the database directly, read-only (WAL: never in the hub's way), from
// --db or from the path the running hub reports. Tables for people, --json and --csv for scripts.
//
// Exit codes: 0 ok; 1 other failure (database unreadable, the hub failed); 2 bad arguments,
// unknown seat, bad date, age or kind; 3 the hub is not running (or not answering); 4 the hub
// refused the request (an illegal phase transition, no crew lockout to release, ...).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/files.hpp"
#include "common/local_control.hpp"
#include "common/numbers.hpp"
#include "common/version.hpp"
#include "hub_runtime/control_socket.hpp"
#include "storage/cabin_store.hpp"
#include "storage/time_text.hpp"

namespace {

using nlohmann::json;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNotRunning = 3;
constexpr int kExitRefused = 4;

enum class Format { kTable, kJson, kCsv };

struct Options {
  int domain = 0;
  std::string socket;
  std::string db;
  std::string actor = "crew";
  int timeout_ms = 5000;
  bool json = false;
  bool csv = false;
  Format format() const { return json ? Format::kJson : csv ? Format::kCsv : Format::kTable; }
};

// An error the user sees: "cabin-ctl: <message>" on stderr and this exit code.
struct Failure {
  int code;
  std::string message;
};

[[noreturn]] void fail(int code, std::string message) { throw Failure{code, std::move(message)}; }

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string scalar_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  if (v.is_array()) {
    std::string out;
    for (const json& item : v) out += (out.empty() ? "" : ";") + scalar_text(item);
    return out;
  }
  return v.dump();
}

void print_csv(const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows) {
  for (std::size_t i = 0; i < header.size(); ++i)
    std::cout << (i ? "," : "") << csv_cell(header[i]);
  std::cout << "\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) std::cout << (i ? "," : "") << csv_cell(row[i]);
    std::cout << "\n";
  }
}

void print_table(const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t i = 0; i < header.size(); ++i) width[i] = header[i].size();
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) {
      width[i] = std::max(width[i], row[i].size());
    }
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      out += cells[i];
      if (i + 1 < cells.size()) out += std::string(width[i] - cells[i].size() + 2, ' ');
    }
    std::cout << out << "\n";
  };
  line(header);
  for (const auto& row : rows) line(row);
}

void print_rows(Format format, const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows, const json& as_json) {
  if (format == Format::kJson) {
    std::cout << as_json.dump(2) << "\n";
  } else if (format == Format::kCsv) {
    print_csv(header, rows);
  } else if (rows.empty()) {
    std::cout << "(none)\n";
  } else {
    print_table(header, rows);
  }
}

std::string utc(std::int64_t ms) {
  std::string t = storage::format_utc_ms(ms);  // 2026-03-01T10:00:00.000Z
  return t.substr(0, 19) + "Z";
}

std::string seconds(std::int64_t ms) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(ms < 10'000 ? 1 : 0) << static_cast<double>(ms) / 1000.0
      << " s";
  return out.str();
}

// ---- talking to the hub ----------------------------------------------------------------

json ask_hub(const Options& o, json request) {
  request["actor"] = o.actor;
  // The hub does not act on a request this call has stopped waiting for.
  common::set_deadline(request, o.timeout_ms);
  const cabin_hub::ControlReply r =
      cabin_hub::control_request(o.socket, request.dump(), o.timeout_ms);
  switch (r.status) {
    case cabin_hub::ControlStatus::kOk:
      break;
    case cabin_hub::ControlStatus::kNotRunning:
      fail(kExitNotRunning, "cabin-hub is not running (no hub answers on " + o.socket +
                                "; start it, or check --domain / --control-socket)");
    case cabin_hub::ControlStatus::kTimeout:
      fail(kExitNotRunning, "cabin-hub is not answering on " + o.socket + ": " + r.error);
    case cabin_hub::ControlStatus::kFailed:
      fail(kExitFailed, r.error);
  }
  json answer = json::parse(r.line, nullptr, false);
  if (!answer.is_object() || !answer.contains("ok")) {
    fail(kExitFailed, "the hub sent an answer that is not JSON: " + r.line);
  }
  if (!answer["ok"].get<bool>()) {
    const std::string error = answer.value("error", "internal");
    const std::string message = answer.value("message", "");
    const int code = error == "bad_request" || error == "unknown_seat" ? kExitUsage
                     : error == "refused" || error == "forbidden"      ? kExitRefused
                     : error == "deadline_exceeded"                    ? kExitNotRunning
                                                                       : kExitFailed;
    fail(code, message.empty() ? error : message);
  }
  return answer.value("result", json::object());
}

// A request whose answer is a small object: JSON as is, CSV as one row of its scalars, a table
// as "key: value" lines.
void print_result(const Options& o, const json& result) {
  if (o.format() == Format::kJson) {
    std::cout << result.dump(2) << "\n";
    return;
  }
  std::vector<std::string> header;
  std::vector<std::string> row;
  for (const auto& [key, value] : result.items()) {
    if (value.is_object()) {
      for (const auto& [k, v] : value.items()) {
        if (v.is_object()) continue;
        header.push_back(key + "." + k);
        row.push_back(scalar_text(v));
      }
    } else {
      header.push_back(key);
      row.push_back(scalar_text(value));
    }
  }
  if (o.format() == Format::kCsv) {
    print_csv(header, {row});
    return;
  }
  for (std::size_t i = 0; i < header.size(); ++i) std::cout << header[i] << ": " << row[i] << "\n";
}

// ---- status: the seat map --------------------------------------------------------------

std::string mode_short(const json& seat) {
  if (!seat.value("heard", false)) return "----";
  static const std::map<std::string, std::string> kShort = {
      {"off", "OFF"},     {"auto", "AUTO"}, {"manual", "MAN"},
      {"locked", "LOCK"}, {"safe", "SAFE"}, {"maintenance", "MAINT"}};
  auto it = kShort.find(seat.value("mode", ""));
  return it == kShort.end() ? "?" : it->second;
}

std::string mark(const json& seat) {
  std::string m;
  if (seat.value("silent", false)) {
    m = "silent";
  } else if (seat.value("compliant", false)) {
    m = "ok";
  } else {
    m = "wait " + std::to_string(seat.value("pending_ms", 0) / 1000) + "s";
  }
  if (!seat.value("faults", json::array()).empty() ||
      !seat.value("latched_faults", json::array()).empty()) {
    m += " !F";
  }
  if (seat.value("drifting", false)) m += " ~";
  return m;
}

std::pair<int, std::string> split_seat(const std::string& id) {
  std::size_t digits = 0;
  while (digits < id.size() && std::isdigit(static_cast<unsigned char>(id[digits]))) ++digits;
  return {common::parse_number<int>(id.substr(0, digits)).value_or(0), id.substr(digits)};
}

void print_seat_map(const json& s) {
  const json& l = s["lockout"];
  const json& c = s["cabin"];
  std::cout << "phase    " << s.value("phase", "?") << " since "
            << utc(s.value("phase_since_ms", std::int64_t{0})) << "\n";
  std::cout << "lockout  ";
  if (l.value("active", false)) {
    std::cout << "ON (" << l.value("reason", "?") << ")";
  } else {
    std::cout << "off";
  }
  std::cout << ", seq " << l.value("seq", 0) << ": " << l.value("compliant", 0) << "/"
            << l.value("seats", 0) << " seats compliant";
  if (l.value("longest_pending_ms", 0) > 0) {
    std::cout << ", longest pending " << seconds(l.value("longest_pending_ms", std::int64_t{0}));
  }
  std::cout << "\ncabin    ";
  if (c.value("pressure_valid", false)) {
    std::cout << std::fixed << std::setprecision(1) << c.value("pressure_kpa", 0.0) << " kPa, "
              << std::setprecision(0) << c.value("altitude_ft", 0.0) << " ft, " << std::showpos
              << c.value("climb_fpm", 0.0) << std::noshowpos << " ft/min ("
              << c.value("seats_used", 0) << " seats)";
  } else {
    std::cout << "pressure unknown (too few seats report it)";
  }
  std::cout << (c.value("depressurized", false)
                    ? "  DEPRESSURIZED (" + c.value("depressurization_cause", "?") + ")"
                    : "")
            << "\n";
  // The hub's own trouble first, above the seat map: the technician's reason to look.
  const std::int64_t now_ms = s.value("hub_time_ms", std::int64_t{0});
  for (const json& a : s.value("alarms", json::array())) {
    std::cout << "ALARM    " << a.value("alarm", "?") << " for "
              << seconds(now_ms - a.value("since_ms", now_ms)) << ": " << a.value("cause", "")
              << "\n";
  }
  if (const json& k = s["counters"]; k.value("pending_writes", 0) > 0) {
    std::cout << "storage  " << k.value("pending_writes", 0) << " writes queued, "
              << k.value("records_deferred", 0) << " records left with the seats\n";
  }
  std::cout << "\n";

  std::map<int, std::map<std::string, const json*>> rows;
  std::set<std::string> letters;
  for (const json& seat : s["seats"]) {
    const auto [row, letter] = split_seat(seat.value("seat", ""));
    rows[row][letter] = &seat;
    letters.insert(letter);
  }
  if (rows.empty()) {
    std::cout << "no seats have reported yet\n";
    return;
  }
  constexpr std::size_t kCell = 20;
  auto pad = [](std::string text, std::size_t width) {
    return text.size() >= width ? text + " " : text + std::string(width - text.size(), ' ');
  };
  std::cout << pad("row", 5);
  for (const std::string& letter : letters) std::cout << pad(letter, kCell);
  std::cout << "\n";
  for (const auto& [row, seats] : rows) {
    std::cout << pad(std::to_string(row), 5);
    for (const std::string& letter : letters) {
      auto it = seats.find(letter);
      std::string cell;
      if (it != seats.end())
        cell =
            std::to_string(row) + letter + " " + mode_short(*it->second) + " " + mark(*it->second);
      std::cout << pad(cell, kCell);
    }
    std::cout << "\n";
  }
  std::cout << "\nok compliant, wait Ns pending N s, silent no status, !F fault, ~ drifting "
               "cabin-pressure sensor, ---- never heard\n";
  for (const json& seat : s["seats"]) {
    json faults = seat.value("faults", json::array());
    for (const json& f : seat.value("latched_faults", json::array())) {
      if (std::find(faults.begin(), faults.end(), f) == faults.end()) faults.push_back(f);
    }
    if (!faults.empty()) {
      std::cout << "fault    " << seat.value("seat", "") << ": " << scalar_text(faults) << "\n";
    }
  }
}

void status_command(const Options& o) {
  const json s = ask_hub(o, {{"cmd", "status"}});
  if (o.format() == Format::kJson) {
    std::cout << s.dump(2) << "\n";
  } else if (o.format() == Format::kCsv) {
    std::vector<std::vector<std::string>> rows;
    for (const json& seat : s["seats"]) {
      rows.push_back(
          {seat.value("seat", ""), seat.value("heard", false) ? seat.value("mode", "") : "",
           seat.value("compliant", false) ? "true" : "false",
           seat.value("acknowledged", false) ? "true" : "false",
           seat.value("silent", false) ? "true" : "false",
           std::to_string(seat.value("pending_ms", 0)),
           scalar_text(seat.value("faults", json::array())),
           scalar_text(seat.value("latched_faults", json::array())),
           seat.value("drifting", false) ? "true" : "false", seat.value("passenger", "")});
    }
    print_csv({"seat", "mode", "compliant", "acknowledged", "silent", "pending_ms", "faults",
               "latched_faults", "drifting", "passenger"},
              rows);
  } else {
    print_seat_map(s);
  }
}

// ---- the database (history, due, audit) ------------------------------------------------

std::string db_path(const Options& o) {
  if (!o.db.empty()) return o.db;
  const cabin_hub::ControlReply r =
      cabin_hub::control_request(o.socket, R"({"cmd":"ping"})", o.timeout_ms);
  if (r.status != cabin_hub::ControlStatus::kOk) {
    fail(kExitNotRunning, "cabin-hub is not running (no hub answers on " + o.socket +
                              "), so its database is unknown: give --db PATH to read it directly");
  }
  const json answer = json::parse(r.line, nullptr, false);
  if (!answer.is_object() || !answer.value("ok", false))
    fail(kExitFailed, "bad ping answer: " + r.line);
  return answer["result"].value("db", "");
}

storage::CabinStore open_db(const Options& o) {
  const std::string path = db_path(o);
  storage::StoreOptions options;
  options.database.read_only = true;
  auto store = storage::CabinStore::open(path, options);
  if (!store.ok())
    fail(kExitFailed, "cannot read the database " + path + ": " + store.error().message);
  return std::move(*store);
}

std::optional<std::int64_t> date_option(const std::string& text, const char* name) {
  if (text.empty()) return std::nullopt;
  auto ms = storage::parse_date_utc_ms(text);
  if (!ms.ok()) fail(kExitUsage, std::string(name) + " " + text + ": " + ms.error().message);
  return *ms;
}

void check_known_seat(storage::CabinStore& store, const std::string& seat) {
  if (storage::Status s = storage::validate_seat_id(seat); !s.ok()) {
    fail(kExitUsage, s.error().message);
  }
  auto found = store.seat(seat);
  if (!found.ok() && found.code() == storage::ErrorCode::kNotFound) {
    fail(kExitUsage, "unknown seat " + seat + ": the hub has never heard from it");
  }
  if (!found.ok()) fail(kExitFailed, found.error().message);
}

struct HistoryArgs {
  std::string seat;
  std::string since;
  std::string until;
  std::string kind;
  int limit = 10000;
};

void history_command(const Options& o, const HistoryArgs& a) {
  storage::HistoryFilter filter;
  filter.since_ms = date_option(a.since, "--since");
  filter.until_ms = date_option(a.until, "--until");
  filter.limit = a.limit;
  if (!a.kind.empty()) {
    auto kind = storage::parse_maintenance_kind(a.kind);
    if (!kind.ok()) fail(kExitUsage, "--kind " + a.kind + ": " + kind.error().message);
    filter.kind = *kind;
  }
  storage::CabinStore store = open_db(o);
  if (!a.seat.empty()) {
    check_known_seat(store, a.seat);
    filter.seat_id = a.seat;
  }
  auto records = store.history(filter);
  if (!records.ok()) fail(kExitFailed, records.error().message);
  json out = json::array();
  std::vector<std::vector<std::string>> rows;
  for (const storage::StoredRecord& r : *records) {
    out.push_back({{"record_id", r.record_id},
                   {"seat", r.seat_id},
                   {"kind", storage::to_string(r.kind)},
                   {"started_ms", r.started_ms},
                   {"started", utc(r.started_ms)},
                   {"finished_ms", r.finished_ms},
                   {"passed", r.passed},
                   {"duration_ms", r.duration_ms},
                   {"summary", r.summary},
                   {"details", json::parse(r.details_json, nullptr, false)},
                   {"received_ms", r.received_ms}});
    rows.push_back({r.seat_id, std::string(storage::to_string(r.kind)), utc(r.started_ms),
                    r.passed ? "yes" : "NO", seconds(r.duration_ms), r.record_id, r.summary});
  }
  print_rows(o.format(),
             {"seat", "kind", "started_utc", "passed", "duration", "record_id", "summary"}, rows,
             out);
}

void due_command(const Options& o, const std::string& older_than) {
  auto age = storage::parse_age_ms(older_than);
  if (!age.ok()) fail(kExitUsage, "--older-than " + older_than + ": " + age.error().message);
  storage::CabinStore store = open_db(o);
  const std::int64_t now = storage::system_now_ms();
  auto due = store.due(now, *age);
  if (!due.ok()) fail(kExitFailed, due.error().message);
  json out = json::array();
  std::vector<std::vector<std::string>> rows;
  for (const storage::DueItem& d : *due) {
    json item = {{"seat", d.seat_id}, {"kind", storage::to_string(d.kind)}};
    std::string last = "never";
    std::string days = "";
    if (d.last_passed_ms) {
      item["last_passed_ms"] = *d.last_passed_ms;
      item["days_ago"] = (now - *d.last_passed_ms) / storage::kMsPerDay;
      last = utc(*d.last_passed_ms);
      days = std::to_string((now - *d.last_passed_ms) / storage::kMsPerDay);
    } else {
      item["last_passed_ms"] = nullptr;
    }
    out.push_back(item);
    rows.push_back({d.seat_id, std::string(storage::to_string(d.kind)), last, days});
  }
  print_rows(o.format(), {"seat", "kind", "last_passed_utc", "days_ago"}, rows, out);
}

// Without a version: one row per stored version of the seat's calibration set (oldest first).
// With one: that set's document itself (--json: with its metadata), for a technician to keep or
// load into a seat (calibration = FILE).
void calibration_command(const Options& o, const std::string& seat, std::optional<int> version) {
  storage::CabinStore store = open_db(o);
  check_known_seat(store, seat);
  if (version) {
    auto set = store.calibration(seat, *version);
    if (!set.ok() && set.code() == storage::ErrorCode::kNotFound) {
      fail(kExitUsage, "seat " + seat + " has no calibration set version " +
                           std::to_string(*version) + " (cabin-ctl calibration " + seat +
                           " lists them)");
    }
    if (!set.ok()) fail(kExitFailed, set.error().message);
    const json document = json::parse(set->calibration_json, nullptr, false);
    if (o.format() == Format::kJson) {
      std::cout << json{{"seat", set->seat_id},
                        {"version", set->version},
                        {"set_id", set->set_id},
                        {"format_version", set->format_version},
                        {"mat", set->mat_name},
                        {"created_ms", set->created_ms},
                        {"created", utc(set->created_ms)},
                        {"received_ms", set->received_ms},
                        {"calibration", document}}
                       .dump(2)
                << "\n";
    } else {
      std::cout << document.dump(2) << "\n";
    }
    return;
  }
  auto versions = store.calibration_versions(seat);
  if (!versions.ok()) fail(kExitFailed, versions.error().message);
  json out = json::array();
  std::vector<std::vector<std::string>> rows;
  for (const storage::CalibrationVersion& v : *versions) {
    out.push_back({{"seat", seat},
                   {"version", v.version},
                   {"set_id", v.set_id},
                   {"format_version", v.format_version},
                   {"mat", v.mat_name},
                   {"created_ms", v.created_ms},
                   {"created", utc(v.created_ms)},
                   {"received_ms", v.received_ms},
                   {"received", utc(v.received_ms)},
                   {"unit", v.unit_serial.empty() ? json(nullptr) : json(v.unit_serial)}});
    rows.push_back({seat, std::to_string(v.version), utc(v.created_ms), utc(v.received_ms),
                    v.mat_name, v.unit_serial, v.set_id});
  }
  print_rows(o.format(),
             {"seat", "version", "created_utc", "received_utc", "mat", "unit", "set_id"}, rows,
             out);
}

// Without --unit: the unit installed at each seat now, in cabin order. With one: where that unit
// has been installed in this cabin, oldest first (an unknown unit is a usage error).
void units_command(const Options& o, const std::string& unit) {
  storage::CabinStore store = open_db(o);
  auto installations = unit.empty() ? store.current_installations() : store.unit_history(unit);
  if (!installations.ok() && installations.code() == storage::ErrorCode::kInvalidArgument) {
    fail(kExitUsage, installations.error().message);
  }
  if (!installations.ok()) fail(kExitFailed, installations.error().message);
  if (!unit.empty() && installations->empty()) {
    fail(kExitUsage, "unit " + unit +
                         " has never been installed in this cabin (cabin-ctl units lists the "
                         "installed ones)");
  }
  json out = json::array();
  std::vector<std::vector<std::string>> rows;
  for (const storage::Installation& i : *installations) {
    out.push_back({{"unit", i.unit_serial},
                   {"seat", i.seat_id},
                   {"from_ms", i.from_ms},
                   {"from", utc(i.from_ms)},
                   {"to_ms", i.to_ms ? json(*i.to_ms) : json(nullptr)},
                   {"to", i.to_ms ? json(utc(*i.to_ms)) : json(nullptr)}});
    rows.push_back({i.unit_serial, i.seat_id, utc(i.from_ms), i.to_ms ? utc(*i.to_ms) : ""});
  }
  print_rows(o.format(), {"unit", "seat", "from_utc", "to_utc"}, rows, out);
}

void audit_command(const Options& o, const HistoryArgs& a) {
  storage::AuditFilter filter;
  filter.since_ms = date_option(a.since, "--since");
  filter.until_ms = date_option(a.until, "--until");
  filter.limit = a.limit;
  if (!a.kind.empty()) filter.kind = a.kind;
  storage::CabinStore store = open_db(o);
  if (!a.seat.empty()) {
    if (storage::Status s = storage::validate_seat_id(a.seat); !s.ok())
      fail(kExitUsage, s.error().message);
    filter.seat_id = a.seat;
  }
  auto entries = store.audit(filter);
  if (!entries.ok()) fail(kExitFailed, entries.error().message);
  json out = json::array();
  std::vector<std::vector<std::string>> rows;
  for (const storage::AuditEntry& e : *entries) {
    out.push_back({{"audit_id", e.audit_id},
                   {"time_ms", e.time_ms},
                   {"time", utc(e.time_ms)},
                   {"actor", e.actor},
                   {"kind", e.kind},
                   {"seat", e.seat_id ? json(*e.seat_id) : json(nullptr)},
                   {"detail", json::parse(e.detail, nullptr, false)}});
    rows.push_back({utc(e.time_ms), e.kind, e.seat_id.value_or(""), e.actor, e.detail});
  }
  print_rows(o.format(), {"time_utc", "kind", "seat", "actor", "detail"}, rows, out);
}

int env_domain() {
  const char* text = std::getenv("CABIN_DOMAIN");
  if (text == nullptr || *text == '\0') return 0;
  const std::optional<int> v = common::parse_number<int>(text);
  return v && *v >= 0 && *v <= 232 ? *v : 0;
}

// The subcommands' arguments, as CLI11 fills them.
struct Arguments {
  std::string phase;
  std::string on_off;
  std::string reason;
  std::string seat;  // assign, clear, maintain, reset (or "depressurization")
  std::string passenger;
  std::string model;
  std::optional<double> lumbar;
  std::string procedure;
  HistoryArgs history;
  HistoryArgs audit;
  std::string older_than;
  std::string calibration_seat;
  std::optional<int> calibration_version;
  std::string unit;
  std::string manifest_file;
};

struct Subcommands {
  CLI::App* status = nullptr;
  CLI::App* phase = nullptr;
  CLI::App* lockout = nullptr;
  CLI::App* assign = nullptr;
  CLI::App* clear = nullptr;
  CLI::App* erase = nullptr;
  CLI::App* manifest = nullptr;
  CLI::App* maintain = nullptr;
  CLI::App* reset = nullptr;
  CLI::App* history = nullptr;
  CLI::App* audit = nullptr;
  CLI::App* due = nullptr;
  CLI::App* calibration = nullptr;
  CLI::App* units = nullptr;
};

void add_global_options(CLI::App& app, Options& o) {
  app.add_option("--domain", o.domain, "DDS domain of the hub (default: $CABIN_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--control-socket", o.socket,
                 "the hub's socket (default: /run/cabin-hub/cabin-hub-<domain>.sock)");
  app.add_option("--db", o.db,
                 "read history/due/audit/calibration from this database file (read-only)");
  app.add_option("--actor", o.actor, "who asks, for the audit trail (e.g. crew:FA2)");
  app.add_option("--timeout-ms", o.timeout_ms, "how long to wait for the hub")
      ->check(CLI::Range(100, 600'000));
  auto* json_flag = app.add_flag("--json", o.json, "JSON output");
  app.add_flag("--csv", o.csv, "CSV output")->excludes(json_flag);
}

// The requests to the running hub.
void add_hub_commands(CLI::App& app, Arguments& a, Subcommands& s) {
  s.status = app.add_subcommand("status", "the cabin as a seat map: mode, compliance, faults");
  s.phase = app.add_subcommand("phase", "change the flight phase");
  s.phase
      ->add_option("PHASE", a.phase,
                   "boarding, taxi_out, takeoff, climb, cruise, descent, approach, landing, "
                   "taxi_in, deboarding")
      ->required();
  s.lockout = app.add_subcommand("lockout", "crew lockout on or off");
  s.lockout->add_option("STATE", a.on_off, "on or off")
      ->required()
      ->check(CLI::IsMember({"on", "off"}));
  s.lockout->add_option("--reason", a.reason, "turbulence, emergency or crew (for on)");
  s.assign = app.add_subcommand("assign", "assign a passenger (sends the profile)");
  s.assign->add_option("SEAT", a.seat, "seat id, e.g. 12C")->required();
  s.assign->add_option("--passenger", a.passenger, "pseudonymous passenger id")->required();
  s.assign->add_option("--model", a.model, "ideal model for a new profile: zenk or mergl");
  s.assign->add_option("--lumbar", a.lumbar, "lumbar preference -1..1");
  s.clear = app.add_subcommand("clear", "clear a seat's passenger");
  s.clear->add_option("SEAT", a.seat, "seat id")->required();
  s.erase = app.add_subcommand(
      "erase", "erase a passenger's profile (asked for on the ground; gate-sync does it)");
  s.erase->add_option("PASSENGER", a.passenger, "pseudonymous passenger id")->required();
  s.manifest = app.add_subcommand(
      "manifest", "the next flight's passengers, for their profiles from the ground (gate-sync)");
  s.manifest->add_option("FILE", a.manifest_file, "one passenger id a line, '#' comments")
      ->required();
  s.maintain = app.add_subcommand("maintain", "start a maintenance procedure on a seat");
  s.maintain->add_option("SEAT", a.seat, "seat id")->required();
  s.maintain
      ->add_option("PROCEDURE", a.procedure, "recalibrate, normalize, precondition or zero_check")
      ->required();
  s.reset = app.add_subcommand("reset", "reset a seat's faults, or the depressurization alarm");
  s.reset->add_option("WHAT", a.seat, "a seat id, or 'depressurization'")->required();
}

// The reports read from the database.
void add_database_commands(CLI::App& app, Arguments& a, Subcommands& s) {
  HistoryArgs& h = a.history;
  s.history = app.add_subcommand("history", "maintenance history (reads the database)");
  s.history->add_option("SEAT", h.seat, "only this seat");
  s.history->add_option("--since", h.since, "from this day (YYYY-MM-DD, UTC)");
  s.history->add_option("--until", h.until, "before this day (YYYY-MM-DD, UTC)");
  s.history->add_option("--kind", h.kind,
                        "precondition, normalize, recalibrate, zero_check, fault or finding");
  s.history->add_option("--limit", h.limit, "at most this many")->check(CLI::Range(1, 1'000'000));
  HistoryArgs& t = a.audit;
  s.audit = app.add_subcommand("audit", "the audit trail (reads the database)");
  s.audit->add_option("SEAT", t.seat, "only this seat");
  s.audit->add_option("--since", t.since, "from this day (YYYY-MM-DD, UTC)");
  s.audit->add_option("--until", t.until, "before this day (YYYY-MM-DD, UTC)");
  s.audit->add_option("--kind", t.kind,
                      "phase, lockout, ack, assign, deboard, command, finding, erasure");
  s.audit->add_option("--limit", t.limit, "at most this many")->check(CLI::Range(1, 1'000'000));
  s.due = app.add_subcommand("due", "routine maintenance due (reads the database)");
  s.due->add_option("--older-than", a.older_than, "age, e.g. 90d, 12w, 36h")->required();
  s.calibration =
      app.add_subcommand("calibration", "a seat's stored calibration sets (reads the database)");
  s.calibration->add_option("SEAT", a.calibration_seat, "seat id")->required();
  s.calibration->add_option("--version", a.calibration_version, "print this version's set")
      ->check(CLI::Range(1, 1'000'000));
  s.units = app.add_subcommand(
      "units",
      "the seat unit installed at each seat, or one unit's installations (reads the "
      "database)");
  s.units->add_option("--unit", a.unit, "this unit's installations, oldest first");
}

// A manifest file's passenger ids: one a line, blank lines and '#' comments skipped. Throws
// Failure naming the file and line of one that is not an id.
std::vector<std::string> manifest_ids(const std::string& path) {
  const auto text = common::read_file(path);
  if (!text) fail(kExitUsage, "manifest " + path + ": cannot be read");
  std::vector<std::string> ids;
  std::istringstream lines(*text);
  std::string line;
  for (int n = 1; std::getline(lines, line); ++n) {
    line = line.substr(0, line.find('#'));
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    const bool id =
        std::all_of(line.begin(), line.end(), [](char c) { return c > ' ' && c < 127; });
    if (!id) {
      fail(kExitUsage, "manifest " + path + " line " + std::to_string(n) +
                           ": a passenger id has no spaces (a pseudonym, never a name)");
    }
    ids.push_back(line);
  }
  return ids;
}

// Throws Failure.
void run_hub_command(const Options& o, const Arguments& a, const Subcommands& s) {
  if (s.phase->parsed()) {
    print_result(o, ask_hub(o, {{"cmd", "phase"}, {"phase", a.phase}}));
  } else if (s.lockout->parsed()) {
    json request = {{"cmd", "lockout"}, {"on", a.on_off == "on"}};
    if (a.on_off == "on" && a.reason.empty()) {
      fail(kExitUsage, "lockout on needs --reason turbulence|emergency|crew");
    }
    if (!a.reason.empty()) request["reason"] = a.reason;
    print_result(o, ask_hub(o, request));
  } else if (s.assign->parsed()) {
    json request = {{"cmd", "assign"}, {"seat", a.seat}, {"passenger", a.passenger}};
    if (!a.model.empty()) request["model"] = a.model;
    if (a.lumbar) request["lumbar"] = *a.lumbar;
    print_result(o, ask_hub(o, request));
  } else if (s.clear->parsed()) {
    print_result(o, ask_hub(o, {{"cmd", "clear"}, {"seat", a.seat}}));
  } else if (s.manifest->parsed()) {
    print_result(o,
                 ask_hub(o, {{"cmd", "manifest"}, {"passengers", manifest_ids(a.manifest_file)}}));
  } else if (s.erase->parsed()) {
    print_result(o, ask_hub(o, {{"cmd", "erase"}, {"passenger", a.passenger}}));
  } else if (s.maintain->parsed()) {
    print_result(o, ask_hub(o, {{"cmd", "maintain"}, {"seat", a.seat}, {"kind", a.procedure}}));
  } else if (s.reset->parsed()) {
    print_result(o, a.seat == "depressurization"
                        ? ask_hub(o, {{"cmd", "reset_depressurization"}})
                        : ask_hub(o, {{"cmd", "reset"}, {"seat", a.seat}}));
  }
}

// Throws Failure.
void run_command(const Options& o, const Arguments& a, const Subcommands& s) {
  if (s.status->parsed()) {
    status_command(o);
  } else if (s.history->parsed()) {
    history_command(o, a.history);
  } else if (s.audit->parsed()) {
    audit_command(o, a.audit);
  } else if (s.due->parsed()) {
    due_command(o, a.older_than);
  } else if (s.calibration->parsed()) {
    calibration_command(o, a.calibration_seat, a.calibration_version);
  } else if (s.units->parsed()) {
    units_command(o, a.unit);
  } else {
    run_hub_command(o, a, s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-ctl: the cabin hub for crew and technicians"};
  common::add_version_flag(app, "cabin-ctl");
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand: `cabin-ctl status --json`
  Options o;
  o.domain = env_domain();
  Arguments a;
  Subcommands s;
  add_global_options(app, o);
  add_hub_commands(app, a, s);
  add_database_commands(app, a, s);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  if (o.socket.empty()) o.socket = cabin_hub::default_control_socket(o.domain);
  try {
    run_command(o, a, s);
  } catch (const Failure& f) {
    std::cerr << "cabin-ctl: " << f.message << "\n";
    return f.code;
  } catch (const std::exception& e) {
    std::cerr << "cabin-ctl: " << e.what() << "\n";
    return kExitFailed;
  }
  return kExitOk;
}
