// The IDL mapping of the DDS link: the agent's values <-> the generated cabin types (cabin.idl,
// proto/samples.hpp). Functions without state, DDS entities or log (map_sample alone reads the
// wall clock, for its agent_time_ms): what they cannot map they say in their result, and the
// caller decides what to log.
//
//   cabin::SeatMode mode = dds_link::seat_mode(status);
//   std::uint32_t bits = dds_link::to_idl_faults(status.faults);
//   AgentRequest r = dds_link::lockout_request(cabin_state);
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "agent/agent.hpp"
#include "cabinPubSubTypes.h"
#include "cabin_link/agent_cabin_link.hpp"
#include "dds_outbox.hpp"
#include "sensing/pressure_map.hpp"

namespace seat_agent::dds_link {

// value within [lo, hi] as a float; a NaN or an infinity is lo.
float clamped(double value, double lo, double hi);
// text cut to max bytes, control characters replaced by spaces: fits a bounded IDL string.
std::string bounded(std::string text, std::size_t max);

safety::LockoutReason from_idl(cabin::LockoutReason reason);
// The procedures a hub may start; std::nullopt for the record-only kinds (fault, finding).
std::optional<MaintenanceKind> from_idl(cabin::MaintenanceKind kind);
cabin::MaintenanceKind to_idl(MaintenanceKind kind);
std::string maintenance_name(cabin::MaintenanceKind kind);  // "normalize", "fault", ...
// Supervisor faults (safety::kFault*) -> the cabin's FAULT_* bits.
std::uint32_t to_idl_faults(std::uint32_t faults);
// The seat's mode as the cabin sees it: a latched fault or the supervisor's state first.
cabin::SeatMode seat_mode(const AgentStatus& s);

// Hub -> agent.
// A CabinState's lockout; an active lockout without a reason is the crew's.
AgentRequest lockout_request(const cabin::CabinState& s);
// An assigned passenger's profile; the learned set-points only when the profile has them.
PassengerPreference preference_of(const cabin::PassengerProfile& p);
// A hub's answer to a calibration request that found a set.
AgentRequest restore_request(const cabin::CalibrationRestore& m);

// Agent -> hub.
// The mat's pressures; std::nullopt for a map the sample cannot carry (empty, or more cells than
// MAP_CELLS_MAX). sample_seq is left to the caller.
std::optional<cabin::SeatPressureMap> map_sample(const std::string& seat_id, const PressureMap& p);
// The faults a "safety" event latched (those of its "set" field that are latched kinds), comma
// separated; std::nullopt when it latched none.
std::optional<std::string> latched_names(const AgentEvent& e);
// The record of those faults: a MAINT_FAULT record, not passed, finished at now_ms.
cabin::MaintenanceRecord fault_record(const AgentEvent& e, const std::string& names,
                                      const std::string& seat_id, const std::string& record_id,
                                      std::int64_t now_ms);
// A damaged outbox, for the technician: a MAINT_FINDING, not passed, naming the copy kept aside
// (records in it may never have reached the hub).
cabin::MaintenanceRecord outbox_damage_record(const OutboxDamage& damage,
                                              const std::string& outbox_path,
                                              const std::string& seat_id,
                                              const std::string& record_id, std::int64_t now_ms);
// A procedure's record; the agent's record has a monotonic clock, so it is placed as having
// ended at now_ms.
cabin::MaintenanceRecord procedure_record(const MaintenanceRecord& rec, const std::string& seat_id,
                                          const std::string& record_id, std::int64_t now_ms);
// The id of the calibration set a procedure's record brings: "<record_id>-cal".
std::string calibration_set_id(const std::string& record_id);
// A passed normalization / recalibration's new set as compact JSON (the file on the seat keeps
// the readable form), under calibration_set_id(record_id); or why it cannot be sent.
std::variant<cabin::CalibrationSetMsg, std::string> calibration_set(const CalibrationSet& cal,
                                                                    const std::string& seat_id,
                                                                    const std::string& record_id,
                                                                    std::int64_t now_ms);

}  // namespace seat_agent::dds_link
