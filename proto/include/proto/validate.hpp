// Validation of every message that arrives from the cabin network: a pure function per message
// type returning an empty string when the sample can be used, else a sentence saying what is
// wrong ("SeatStatus 12C: air_spring_kpa[1] = nan kPa is not a finite number"). A sample that
// fails is dropped and counted, never trusted: the generated deserializer accepts any enum value
// and any float, and another vendor's node may send anything the wire format can carry.
//
//   if (std::string why = proto::validate(status); !why.empty()) { ++rejected; log(why); }
//   if (!proto::is_valid_seat_id("12C")) ...
//
// Limits are physical: cabin pressure within the MPXHZ6130A's 15..130 kPa absolute, air-springs
// within -1..10 kPa gauge (the springs work at 0..6 kPa; beyond that is a fault the seat reports,
// not garbage), contact pressure 0..1000 kPa (the FSR saturates near 689 kPa).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "cabinPubSubTypes.h"

namespace proto {

inline constexpr double kCabinPressureMinKpa = 15.0;
inline constexpr double kCabinPressureMaxKpa = 130.0;
inline constexpr double kAirSpringMinKpa = -1.0;
inline constexpr double kAirSpringMaxKpa = 10.0;
inline constexpr double kAirSpringSettableMaxKpa = 6.0;  // what a command or profile may ask for
inline constexpr double kContactPressureMaxKpa = 1000.0;
inline constexpr double kCabinAltitudeMinFt = -2000.0;
inline constexpr double kCabinAltitudeMaxFt = 60000.0;
// A SeatCommand expires at most this long after it is issued (the hub's command_valid_ms range).
inline constexpr std::int64_t kMaxCommandLifetimeMs = 3'600'000;

// A row 1..999 (no leading zero) and a seat letter A..K ("1A", "12C", "101K"): the cabin's one
// rule, the same as storage::validate_seat_id's.
bool is_valid_seat_id(std::string_view id);
// 1..SUMMARY_MAX printable characters; for command, record and passenger ids no spaces either.
bool is_valid_token(std::string_view id);

std::string validate(const cabin::CabinState& m);
std::string validate(const cabin::SeatStatus& m);
std::string validate(const cabin::SeatPressureMap& m);
std::string validate(const cabin::PassengerProfile& m);
std::string validate(const cabin::SeatCommand& m);
std::string validate(const cabin::CommandResult& m);
std::string validate(const cabin::MaintenanceRecord& m);
std::string validate(const cabin::MaintenanceAck& m);
// Calibration sets: the ids, the times and the document's shape. calibration_json must parse as a
// JSON object whose "format" is "seat-calibration", whose "version" and "mat" equal
// format_version and mat_name, and which holds no null and no non-finite number anywhere (a NaN
// printed by a JSON library becomes null). Whether the set fits a mat (sensor count, curves,
// gains > 0) is the seat's check when it applies a set (seat_agent::CalibrationSet).
std::string validate(const cabin::CalibrationSetMsg& m);
std::string validate(const cabin::CalibrationAck& m);
std::string validate(const cabin::CalibrationRequest& m);
std::string validate(const cabin::CalibrationRestore& m);
// The unit serial by common/unit_serial.hpp's rule (never empty: a seat without one sends none).
std::string validate(const cabin::SeatUnit& m);
// The document rule above on its own: empty when usable, else what is wrong.
std::string check_calibration_json(std::string_view json_text, unsigned format_version,
                                   std::string_view mat_name);

}  // namespace proto
