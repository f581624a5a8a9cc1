// The maintenance pages' data: the hub's history of procedures and the due list, read from the
// hub's SQLite file read-only (as cabin-ctl reads them: WAL, so it never blocks the hub's writes
// nor they it). The query's text comes from the URL and is checked here, each bad field named.
//
//   MaintenanceQuery q = maintenance_history("/var/lib/cabin/hub.db",
//                                            {{"seat", "14C"}, {"kind", "zero_check"}}, now_ms);
//   q.http_status;  // 200, 400 (a bad filter), 503 (the database cannot be read)
//   q.body;         // {"records": [{record_id, seat, kind, started_ms, passed, summary,
//                   //   duration_ms, details}, ...]} or {"ok": false, "error", "message"}
//   maintenance_due(db, {{"older_than", "90d"}}, now_ms);  // {"due": [{seat, kind,
//   last_passed_ms}]}
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace cabin_panel {

struct MaintenanceQuery {
  int http_status = 200;
  nlohmann::json body;
};

// Filters: seat, kind, since, until (YYYY-MM-DD), limit (1..1000, default 200).
MaintenanceQuery maintenance_history(const std::string& db,
                                     const std::map<std::string, std::string>& query,
                                     std::int64_t now_ms);
// Filters: older_than (default 90d), seat, kind.
MaintenanceQuery maintenance_due(const std::string& db,
                                 const std::map<std::string, std::string>& query,
                                 std::int64_t now_ms);

}  // namespace cabin_panel
