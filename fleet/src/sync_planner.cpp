#include "fleet/sync_planner.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace fleet {

namespace {

using nlohmann::json;

constexpr std::string_view kStateFormat = "gate-uplink-state";

// Appends the first `count` items of `from` (kinds in batch order) from position `at` on.
template <typename Item>
void take(const std::vector<Item>& from, std::vector<Item>& to, std::size_t& at,
          std::size_t& room) {
  while (at < from.size() && room > 0) {
    to.push_back(from[at++]);
    --room;
  }
}

}  // namespace

std::vector<Batch> cut_batches(const Batch& items, std::size_t max_items) {
  max_items = std::max<std::size_t>(max_items, 1);
  std::vector<Batch> out;
  std::array<std::size_t, 7> at{};
  while (true) {
    Batch b{.aircraft_id = items.aircraft_id};
    std::size_t room = max_items;
    take(items.records, b.records, at[0], room);
    take(items.calibration_sets, b.calibration_sets, at[1], room);
    take(items.findings, b.findings, at[2], room);
    take(items.audit_rows, b.audit_rows, at[3], room);
    take(items.contributions, b.contributions, at[4], room);
    take(items.installations, b.installations, at[5], room);
    take(items.removals, b.removals, at[6], room);
    if (b.item_count() == 0) break;
    out.push_back(std::move(b));
  }
  return out;
}

SyncPlanner::SyncPlanner(UplinkState state, BackoffPolicy backoff)
    : state_(std::move(state)), backoff_(backoff), cursor_seq_(state_.confirmed_seq + 1) {}

void SyncPlanner::add(Batch batch) {
  if (batch.item_count() == 0) return;
  batch.aircraft_id = state_.aircraft_id;
  batch.batch_seq = state_.next_seq++;
  state_.pending.emplace(batch.batch_seq, std::move(batch));
}

const Batch* SyncPlanner::next_to_send(std::int64_t now_ms) const {
  if (now_ms < retry_at_ms_) return nullptr;
  const auto it = state_.pending.lower_bound(cursor_seq_);
  return it == state_.pending.end() ? nullptr : &it->second;
}

void SyncPlanner::on_reply(const BatchReply& reply, std::int64_t now_ms) {
  (void)now_ms;
  failures_ = 0;
  retry_at_ms_ = 0;
  state_.confirmed_seq = std::max(state_.confirmed_seq, reply.confirmed_seq);
  state_.pending.erase(state_.pending.begin(), state_.pending.upper_bound(state_.confirmed_seq));
  cursor_seq_ =
      reply.confirmed_seq >= reply.batch_seq ? reply.batch_seq + 1 : state_.confirmed_seq + 1;
  cursor_seq_ = std::max(cursor_seq_, state_.confirmed_seq + 1);
}

void SyncPlanner::on_failure(std::int64_t now_ms) {
  ++failures_;
  std::int64_t wait_ms = backoff_.first_ms;
  for (int i = 1; i < failures_ && wait_ms < backoff_.max_ms; ++i) wait_ms *= 2;
  retry_at_ms_ = now_ms + std::min(wait_ms, backoff_.max_ms);
  cursor_seq_ = state_.confirmed_seq + 1;
}

std::string state_to_json(const UplinkState& state) {
  json pending = json::array();
  for (const auto& [seq, batch] : state.pending)
    pending.push_back(json::parse(batch_to_json(batch)));
  return json{{"format", kStateFormat},
              {"aircraft_id", state.aircraft_id},
              {"marks",
               {{"record_rowid", state.marks.record_rowid},
                {"calibration_rowid", state.marks.calibration_rowid},
                {"audit_id", state.marks.audit_id},
                {"installation_id", state.marks.installation_id},
                {"open_installations", state.marks.open_installations}}},
              {"next_seq", state.next_seq},
              {"confirmed_seq", state.confirmed_seq},
              {"pending", std::move(pending)}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

Result<UplinkState> state_from_json(std::string_view text) {
  const auto invalid = [](const std::string& why) {
    return Error{ErrorCode::kInvalidArgument, "uplink state: " + why};
  };
  json root = json::parse(text, nullptr, false);
  if (!root.is_object() || root.value("format", "") != kStateFormat) {
    return invalid("not a JSON object with \"format\": \"gate-uplink-state\"");
  }
  try {
    UplinkState s;
    s.aircraft_id = root.at("aircraft_id").get<std::string>();
    const json& m = root.at("marks");
    s.marks = {m.at("record_rowid").get<std::int64_t>(),
               m.at("calibration_rowid").get<std::int64_t>(), m.at("audit_id").get<std::int64_t>()};
    // Absent from a state written before installations were sent: none sent yet.
    s.marks.installation_id = m.value("installation_id", std::int64_t{0});
    s.marks.open_installations = m.value("open_installations", std::vector<std::int64_t>{});
    s.next_seq = root.at("next_seq").get<std::int64_t>();
    s.confirmed_seq = root.at("confirmed_seq").get<std::int64_t>();
    for (const json& b : root.at("pending")) {
      auto batch = batch_from_json(b.dump());
      if (!batch.ok()) return invalid(batch.error().message);
      s.pending.emplace(batch->batch_seq, std::move(*batch));
    }
    return s;
  } catch (const json::exception& e) {
    return invalid(e.what());
  }
}

}  // namespace fleet
