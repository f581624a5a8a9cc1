#include "fleet/uplink.hpp"

#include "common/files.hpp"
#include "fleet/batch_json.hpp"

namespace fleet {

Result<Uplink> Uplink::open(std::string aircraft_id, UplinkOptions options) {
  UplinkState state{.aircraft_id = aircraft_id};
  if (auto text = common::read_file(options.state_path)) {
    auto loaded = state_from_json(*text);
    if (!loaded.ok()) {
      return Error{ErrorCode::kInvalidArgument, options.state_path + ": " + loaded.error().message};
    }
    if (loaded->aircraft_id != aircraft_id) {
      return Error{
          ErrorCode::kInvalidArgument,
          options.state_path + ": the state of " + loaded->aircraft_id + ", not of " + aircraft_id};
    }
    state = std::move(*loaded);
  }
  SyncPlanner planner(std::move(state), options.backoff);
  return Uplink(std::move(options), std::move(planner));
}

Status Uplink::save() const {
  if (auto e = common::write_file_atomically(options_.state_path, state_to_json(planner_.state()),
                                             common::Sync::kYes)) {
    return Error{ErrorCode::kUnreachable, *e};
  }
  return {};
}

Status Uplink::enqueue(const Batch& items, const CabinMarks& marks) {
  const UplinkState before = planner_.state();
  for (Batch& b : cut_batches(items, options_.max_batch_items)) planner_.add(std::move(b));
  planner_.mutable_state().marks = marks;
  if (auto s = save(); !s.ok()) {
    planner_.mutable_state() = before;
    return s;
  }
  return {};
}

Result<BatchReply> Uplink::send_next(std::int64_t now_ms) {
  const Batch* batch = planner_.next_to_send(now_ms);
  if (batch == nullptr) return Error{ErrorCode::kNotFound, "no batch due"};
  const std::int64_t seq = batch->batch_seq;
  auto response = client_.request("POST", "/v1/batches", batch_to_json(*batch));
  if (!response.ok()) {
    planner_.on_failure(now_ms);
    return Error{response.code(), "batch " + std::to_string(seq) + ": " + response.error().message};
  }
  if (response->status != 200) {
    planner_.on_failure(now_ms);
    return Error{response->status == 403 ? ErrorCode::kRefused : ErrorCode::kUnreachable,
                 "batch " + std::to_string(seq) + ": the ground answered " +
                     std::to_string(response->status) + ": " + response->body};
  }
  auto reply = reply_from_json(response->body);
  if (!reply.ok() || reply->batch_seq != seq ||
      reply->aircraft_id != planner_.state().aircraft_id) {
    planner_.on_failure(now_ms);
    return Error{ErrorCode::kInternal, "batch " + std::to_string(seq) + ": a reply not for it: " +
                                           (reply.ok() ? response->body : reply.error().message)};
  }
  planner_.on_reply(*reply, now_ms);
  if (auto s = save(); !s.ok()) return s.error();  // confirmed on the ground; resent harmlessly
  return reply;
}

Result<SyncOutcome> Uplink::sync(std::int64_t now_ms, int max_requests) {
  SyncOutcome out;
  for (int i = 0; i < max_requests && planner_.next_to_send(now_ms) != nullptr; ++i) {
    auto reply = send_next(now_ms);
    if (!reply.ok()) return reply.error();
    ++out.batches_confirmed;
    out.counts.inserted += reply->counts.inserted;
    out.counts.duplicates += reply->counts.duplicates;
    out.counts.conflicts += reply->counts.conflicts;
  }
  out.confirmed_seq = planner_.state().confirmed_seq;
  out.pending_batches = planner_.pending_batches();
  return out;
}

Result<ManifestProfiles> Uplink::fetch_profiles(const std::vector<std::string>& passenger_ids) {
  auto response = client_.request("GET", profiles_target(passenger_ids));
  if (!response.ok()) return Error{response.code(), "profiles: " + response.error().message};
  if (response->status != 200) {
    return Error{response->status == 403 ? ErrorCode::kRefused : ErrorCode::kUnreachable,
                 "profiles: the ground answered " + std::to_string(response->status) + ": " +
                     response->body};
  }
  return profiles_from_json(response->body);
}

namespace {

Result<ErasureList> erasure_reply(const Result<HttpsResponse>& response, std::string_view format,
                                  const std::string& aircraft_id) {
  if (!response.ok()) return Error{response.code(), "erasures: " + response.error().message};
  if (response->status != 200) {
    return Error{response->status == 403 ? ErrorCode::kRefused : ErrorCode::kUnreachable,
                 "erasures: the ground answered " + std::to_string(response->status) + ": " +
                     response->body};
  }
  auto list = erasures_from_json(response->body, format);
  if (!list.ok()) return list.error();
  if (list->aircraft_id != aircraft_id) {
    return Error{ErrorCode::kInternal,
                 "erasures: a reply for " + list->aircraft_id + ", not for " + aircraft_id};
  }
  return list;
}

}  // namespace

Result<std::vector<std::string>> Uplink::fetch_erasures() {
  const std::string& aircraft = planner_.state().aircraft_id;
  auto list = erasure_reply(client_.request("GET", "/v1/erasures"), kErasuresFormat, aircraft);
  if (!list.ok()) return list.error();
  return std::move(list->passengers);
}

Result<std::vector<std::string>> Uplink::confirm_erasures(
    const std::vector<std::string>& passengers) {
  const std::string& aircraft = planner_.state().aircraft_id;
  const std::string body =
      erasures_to_json({.aircraft_id = aircraft, .passengers = passengers}, kErasuresDoneFormat);
  auto list = erasure_reply(client_.request("POST", "/v1/erasures", body), kErasuresConfirmedFormat,
                            aircraft);
  if (!list.ok()) return list.error();
  return std::move(list->passengers);
}

Result<std::vector<UnitCalibration>> Uplink::fetch_unit_calibrations() {
  auto response = client_.request("GET", "/v1/calibrations");
  if (!response.ok()) return Error{response.code(), "calibrations: " + response.error().message};
  if (response->status != 200) {
    return Error{response->status == 403 ? ErrorCode::kRefused : ErrorCode::kUnreachable,
                 "calibrations: the ground answered " + std::to_string(response->status) + ": " +
                     response->body};
  }
  auto list = unit_calibrations_from_json(response->body);
  if (!list.ok()) return list.error();
  const std::string& aircraft = planner_.state().aircraft_id;
  if (list->aircraft_id != aircraft) {
    return Error{ErrorCode::kInternal,
                 "calibrations: a reply for " + list->aircraft_id + ", not for " + aircraft};
  }
  return std::move(list->sets);
}

}  // namespace fleet
