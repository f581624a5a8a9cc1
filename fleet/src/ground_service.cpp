#include "fleet/ground_service.hpp"

#include <chrono>
#include <nlohmann/json.hpp>

#include "fleet/batch_json.hpp"
#include "fleet/erasure.hpp"
#include "fleet/erasure_plan.hpp"
#include "fleet/profiles_json.hpp"
#include "fleet/unit_calibration_query.hpp"

namespace fleet {

namespace {

HttpsResponse error_response(int status, const Error& error) {
  return HttpsResponse{.status = status,
                       .body = nlohmann::json{{"error", std::string(to_string(error.code))},
                                              {"message", error.message}}
                                   .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
}

TimeMs system_now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int http_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return 400;
    case ErrorCode::kRefused:
      return 403;
    case ErrorCode::kNotFound:
      return 404;
    case ErrorCode::kUnreachable:
    case ErrorCode::kRetry:
      return 503;
    default:
      return 500;
  }
}

}  // namespace

Result<std::unique_ptr<FleetStore>> StorePool::acquire() {
  {
    std::lock_guard lock(mutex_);
    if (!idle_.empty()) {
      auto store = std::move(idle_.back());
      idle_.pop_back();
      return store;
    }
  }
  auto opened = FleetStore::open(conninfo_, options_);  // outside the lock: it may take seconds
  if (!opened.ok()) return opened.error();
  return std::make_unique<FleetStore>(std::move(*opened));
}

void StorePool::release(std::unique_ptr<FleetStore> store) {
  std::lock_guard lock(mutex_);
  idle_.push_back(std::move(store));
}

Status check_aircraft_identity(std::string_view certified_aircraft,
                               std::string_view batch_aircraft) {
  if (certified_aircraft.empty()) {
    return Error{ErrorCode::kRefused, "no aircraft certificate: a batch for " +
                                          std::string(batch_aircraft) + " is refused"};
  }
  if (certified_aircraft != batch_aircraft) {
    return Error{ErrorCode::kRefused, "the certificate of " + std::string(certified_aircraft) +
                                          " sent a batch for " + std::string(batch_aircraft)};
  }
  return {};
}

HttpsResponse GroundService::handle(const HttpsRequest& request) {
  const std::string path = request.target.substr(0, request.target.find('?'));
  if (path == "/v1/batches" && request.method == "POST") return post_batch(request);
  if (path == "/v1/sync" && request.method == "GET") return get_sync(request);
  if (path == "/v1/profiles" && request.method == "GET") return get_profiles(request);
  if (path == "/v1/erasures" && request.method == "GET") return get_erasures(request);
  if (path == "/v1/erasures" && request.method == "POST") return post_erasures(request);
  if (path == "/v1/calibrations" && request.method == "GET") return get_calibrations(request);
  return error_response(
      404, Error{ErrorCode::kNotFound, "no such request: " + request.method + " " + path});
}

HttpsResponse GroundService::post_batch(const HttpsRequest& request) {
  auto batch = batch_from_json(request.body);
  if (!batch.ok()) {
    log(request.peer_address + " " + request.peer_common_name + ": " + batch.error().message);
    return error_response(400, batch.error());
  }
  if (options_.check_identity) {
    if (auto s = check_aircraft_identity(request.peer_common_name, batch->aircraft_id); !s.ok()) {
      log("refused " + request.peer_address + ": " + s.error().message);
      return error_response(403, s.error());
    }
  }
  auto report =
      stores_.with_store<IngestReport>([&](FleetStore& store) { return store.ingest(*batch); });
  if (!report.ok()) {
    log(batch->aircraft_id + " batch " + std::to_string(batch->batch_seq) + ": " +
        report.error().message);
    return error_response(http_status(report.code()), report.error());
  }
  return HttpsResponse{.body = reply_to_json(BatchReply{.aircraft_id = report->aircraft_id,
                                                        .batch_seq = report->batch_seq,
                                                        .counts = report->counts,
                                                        .batch_was_new = report->batch_was_new,
                                                        .confirmed_seq = report->confirmed_seq})};
}

HttpsResponse GroundService::get_sync(const HttpsRequest& request) {
  if (options_.check_identity && request.peer_common_name.empty()) {
    return error_response(403, Error{ErrorCode::kRefused, "no aircraft certificate"});
  }
  const std::string aircraft = request.peer_common_name;
  auto state =
      stores_.with_store<SyncState>([&](FleetStore& store) { return store.sync_state(aircraft); });
  if (!state.ok() && state.code() != ErrorCode::kNotFound) {
    return error_response(http_status(state.code()), state.error());
  }
  const SyncState s = state.ok() ? *state : SyncState{.aircraft_id = aircraft};
  return HttpsResponse{.body = nlohmann::json{{"aircraft_id", s.aircraft_id},
                                              {"confirmed_seq", s.confirmed_seq},
                                              {"highest_seq", s.highest_seq},
                                              {"updated_ms", s.updated_ms}}
                                   .dump()};
}

HttpsResponse GroundService::get_profiles(const HttpsRequest& request) {
  if (options_.check_identity && request.peer_common_name.empty()) {
    return error_response(403, Error{ErrorCode::kRefused, "no aircraft certificate"});
  }
  auto ids = passengers_from_target(request.target);
  if (!ids.ok()) return error_response(400, ids.error());
  if (ids->size() > kMaxManifestPassengers) {
    return error_response(
        400, Error{ErrorCode::kInvalidArgument, "profiles: " + std::to_string(ids->size()) +
                                                    " passengers asked for, at most " +
                                                    std::to_string(kMaxManifestPassengers)});
  }
  auto found =
      stores_.with_store<ManifestProfiles>([&](FleetStore& store) -> Result<ManifestProfiles> {
        ManifestProfiles out;
        std::vector<std::string> delivered;
        for (const std::string& id : *ids) {
          auto profile = store.profile(id);
          if (profile.ok()) {
            delivered.push_back(id);
            out.profiles.push_back(std::move(*profile));
          } else if (profile.code() == ErrorCode::kNotFound) {
            out.unknown.push_back(id);
          } else {
            return profile.error();
          }
        }
        // The asking aircraft's hub may keep them: an erasure must reach it too.
        if (!request.peer_common_name.empty()) {
          if (auto s = record_deliveries(store.connection(), request.peer_common_name, delivered,
                                         options_.now_ms ? options_.now_ms() : system_now_ms());
              !s.ok()) {
            return s.error();
          }
        }
        return out;
      });
  if (!found.ok()) return error_response(http_status(found.code()), found.error());
  log(request.peer_common_name + ": profiles of " + std::to_string(ids->size()) + " passengers, " +
      std::to_string(found->unknown.size()) + " unknown");
  return HttpsResponse{.body = profiles_to_json(*found)};
}

HttpsResponse GroundService::get_erasures(const HttpsRequest& request) {
  if (request.peer_common_name.empty()) {
    return error_response(403, Error{ErrorCode::kRefused, "no aircraft certificate"});
  }
  const std::string aircraft = request.peer_common_name;
  auto pending = stores_.with_store<std::vector<std::string>>([&](FleetStore& store) {
    return pending_erasures(store.connection(), aircraft, kMaxErasuresPerRequest);
  });
  if (!pending.ok()) return error_response(http_status(pending.code()), pending.error());
  return HttpsResponse{
      .body = erasures_to_json({.aircraft_id = aircraft, .passengers = *pending}, kErasuresFormat)};
}

// The latest set of each unit installed on the certificate's aircraft, made on another one.
HttpsResponse GroundService::get_calibrations(const HttpsRequest& request) {
  if (request.peer_common_name.empty()) {
    return error_response(403, Error{ErrorCode::kRefused, "no aircraft certificate"});
  }
  const std::string aircraft = request.peer_common_name;
  auto sets = stores_.with_store<std::vector<UnitCalibration>>([&](FleetStore& store) {
    return unit_calibrations_for(store.connection(), aircraft, kMaxUnitCalibrationsPerRequest);
  });
  if (!sets.ok()) return error_response(http_status(sets.code()), sets.error());
  if (!sets->empty()) {
    log(aircraft + ": " + std::to_string(sets->size()) + " units' calibration sets from elsewhere");
  }
  return HttpsResponse{
      .body = unit_calibrations_to_json({.aircraft_id = aircraft, .sets = std::move(*sets)})};
}

// An aircraft confirms only its own erasures: the list's aircraft must be the certificate's.
HttpsResponse GroundService::post_erasures(const HttpsRequest& request) {
  auto done = erasures_from_json(request.body, kErasuresDoneFormat);
  if (!done.ok()) return error_response(400, done.error());
  if (auto s = check_aircraft_identity(request.peer_common_name, done->aircraft_id); !s.ok()) {
    log("refused " + request.peer_address + ": " + s.error().message);
    return error_response(403, s.error());
  }
  auto moved = stores_.with_store<std::vector<std::string>>([&](FleetStore& store) {
    return confirm_erasures(store.connection(), done->aircraft_id, done->passengers,
                            options_.now_ms ? options_.now_ms() : system_now_ms());
  });
  if (!moved.ok()) return error_response(http_status(moved.code()), moved.error());
  log(done->aircraft_id + ": " + std::to_string(moved->size()) + " erasures done on board");
  return HttpsResponse{
      .body = erasures_to_json({.aircraft_id = done->aircraft_id, .passengers = *moved},
                               kErasuresConfirmedFormat)};
}

}  // namespace fleet
