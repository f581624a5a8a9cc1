#include "cabin_link/agent_json.hpp"

#include <cmath>

namespace seat_agent {
namespace {

using ojson = nlohmann::ordered_json;

// Two decimals are more than the sensors resolve (one ADC count is ~0.13 kPa).
double round2(double value) { return std::round(value * 100.0) / 100.0; }
double round4(double value) { return std::round(value * 1e4) / 1e4; }

ojson number_or_null(const std::optional<double>& value) {
  return value ? ojson(round2(*value)) : ojson(nullptr);
}

const char* rig_mode_name(RigRequest::Mode mode) {
  switch (mode) {
    case RigRequest::Mode::kNone:
      return "none";
    case RigRequest::Mode::kUniform:
      return "uniform";
    case RigRequest::Mode::kSensor:
      return "sensor";
  }
  return "none";
}

ojson maintenance_json(const MaintenanceStatus& m) {
  ojson out{{"running", m.running}};
  if (m.running) {
    out["kind"] = to_string(m.kind);
    out["origin"] = m.origin;
    out["started_ms"] = m.started_ms;
    out["planned_ms"] = m.planned_ms;
    out["rig_request"] = {{"mode", rig_mode_name(m.request.mode)},
                          {"sensor_id", m.request.sensor_id},
                          {"load_n", m.request.load_n}};
    out["waiting_for_rig"] = m.waiting_for_rig;
  }
  out["records"] = m.records;
  out["last"] = m.last_kind ? ojson{{"kind", to_string(*m.last_kind)},
                                    {"passed", m.last_passed},
                                    {"summary", m.last_summary}}
                            : ojson(nullptr);
  return out;
}

ojson calibration_json(const CalibrationStatus& c) {
  return {{"source", to_string(c.source)},
          {"id", c.id},
          {"set_id", c.set_id.empty() ? ojson(nullptr) : ojson(c.set_id)},
          {"hub_version", c.hub_version ? ojson(*c.hub_version) : ojson(nullptr)},
          {"created_ms", c.created_ms ? ojson(*c.created_ms) : ojson(nullptr)}};
}

ojson link_json(const AgentStatus& s) {
  return {{"state", to_string(s.link)},
          {"reason", s.link_reason},
          {"opens", s.link_stats.opens},
          {"open_failures", s.link_stats.open_failures},
          {"read_errors", s.link_stats.read_errors},
          {"writes", s.link_stats.writes},
          {"writes_dropped", s.link_stats.writes_dropped}};
}

ojson frames_json(const AgentStatus& s) {
  return {
      {"processed", s.frames},
      {"steps", s.steps},
      {"commands", s.commands},
      {"last_frame_age_ms", s.last_frame_age_ms ? ojson(*s.last_frame_age_ms) : ojson(nullptr)}};
}

ojson decoder_json(const firmware_bridge::DecoderStats& d) {
  namespace fb = firmware_bridge;
  ojson dropped = ojson::object();
  for (std::size_t i = 0; i < static_cast<std::size_t>(fb::DropReason::kCount); ++i) {
    if (d.dropped[i] != 0) {
      dropped[std::string(fb::to_string(static_cast<fb::DropReason>(i)))] = d.dropped[i];
    }
  }
  return {{"bytes", d.bytes},
          {"frames", d.frames},
          {"dropped_total", d.dropped_total()},
          {"dropped", dropped},
          {"lost_frames", d.lost_frames},
          {"sequence_restarts", d.sequence_restarts}};
}

ojson lockout_json(const AgentStatus& s) {
  return {{"known", s.lockout.known},
          {"active", s.lockout.active},
          {"reason", safety::to_string(s.lockout.reason)},
          {"seq", s.lockout.seq},
          {"acked_seq", s.acked_lockout_seq ? ojson(*s.acked_lockout_seq) : ojson(nullptr)},
          {"compliant", s.lockout_compliant}};
}

ojson command_json(const AgentStatus& s) {
  return {{"valves", s.command.valves},
          {"compressor_volts", s.command.compressor_volts},
          {"seq", s.command_seq ? ojson(*s.command_seq) : ojson(nullptr)},
          {"requested_valves", s.controller_request.valves},
          {"requested_volts", s.controller_request.compressor_volts}};
}

ojson board_json(const std::optional<firmware_bridge::BoardStatus>& board) {
  if (!board) return nullptr;
  return {{"applied_command_seq", board->applied_command_seq},
          {"valves", board->valves},
          {"compressor_volts", board->compressor_volts},
          {"watchdog_tripped", board->watchdog_tripped},
          {"never_commanded", board->never_commanded}};
}

ojson pneumatics_json(const AgentStatus& s) {
  return {{"valid", s.pneumatics_valid},
          {"cabin_kpa", round2(s.cabin_kpa)},
          {"gauge_kpa", {round2(s.gauge_kpa[0]), round2(s.gauge_kpa[1])}},
          {"inlet_gauge_kpa", number_or_null(s.inlet_gauge_kpa)},
          {"supply_v", number_or_null(s.supply_volts)}};
}

ojson control_json(const AgentStatus& s) {
  const ControllerStatus& c = s.controller;
  return {{"mode", to_string(s.mode)},
          {"manual_level", s.manual_level},
          {"phase", to_string(c.phase)},
          {"setpoint_kpa", {round2(c.setpoint_kpa[0]), round2(c.setpoint_kpa[1])}},
          {"target_kpa", {round2(c.target_kpa[0]), round2(c.target_kpa[1])}},
          {"best_kpa", {round2(c.best_kpa[0]), round2(c.best_kpa[1])}},
          {"cost", round2(c.cost)},
          {"searches", c.searches}};
}

ojson metrics_json(const AgentStatus& s) {
  ojson shares = ojson::object();
  for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
    shares[std::string(mat::to_string(static_cast<mat::Region>(r)))] = round4(s.region_share[r]);
  }
  return {{"has_contact", s.has_contact},
          {"brd_percent", round2(s.brd_percent)},
          {"peak_kpa", round2(s.peak_kpa)},
          {"peak_sensor_id", s.peak_sensor_id},
          {"contact_area_m2", round4(s.contact_area_m2)},
          {"total_force_n", round2(s.total_force_n)},
          {"region_share", shares},
          {"excluded_sensors", s.excluded_count},
          {"saturated_sensors", s.saturated_count}};
}

ojson recording_json(const RecordingInfo& r) {
  return {{"active", r.active},       {"path", r.path},
          {"frames", r.frames},       {"bytes", r.bytes},
          {"max_bytes", r.max_bytes}, {"stopped", r.stopped.empty() ? ojson() : ojson(r.stopped)}};
}

}  // namespace

ojson status_to_json(const AgentStatus& s, const RecordingInfo& recording) {
  return {
      {"seat", s.seat_id},
      {"protocol", firmware_bridge::to_string(s.protocol)},
      {"t_ms", s.t_ms},
      {"stopping", s.stopping},
      {"link", link_json(s)},
      {"frames", frames_json(s)},
      {"decoder", decoder_json(s.link_stats.decoder)},
      {"safety",
       {{"state", safety::to_string(s.safety_state)},
        {"faults", safety::fault_names(s.faults)},
        {"adjustments_allowed", s.adjustments_allowed}}},
      {"lockout", lockout_json(s)},
      {"command", command_json(s)},
      {"board", board_json(s.board)},
      {"pneumatics", pneumatics_json(s)},
      {"control", control_json(s)},
      {"metrics", metrics_json(s)},
      {"recording", recording_json(recording)},
      {"maintenance", maintenance_json(s.maintenance)},
      {"calibration", calibration_json(s.calibration)},
  };
}

ojson reply_to_json(const AgentReply& reply) {
  ojson out;
  out["ok"] = reply.result.ok;
  if (!reply.result.ok) out["error"] = reply.result.error;
  if (!reply.result.note.empty()) out["note"] = reply.result.note;
  if (reply.status) {
    out["status"] = status_to_json(*reply.status, reply.recording.value_or(RecordingInfo{}));
  } else if (reply.recording) {
    out["recording"] = recording_json(*reply.recording);
  }
  return out;
}

}  // namespace seat_agent
