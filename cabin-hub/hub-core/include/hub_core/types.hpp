// Small value types shared by the hub's logic: flight phases, lockout reasons and an error-as-value
// result. The enumerators have the same ordinals as the IDL enums in proto/idl/cabin.idl
// (cabin::FlightPhase, cabin::LockoutReason), so the hub process converts with a static_cast and
// the static_asserts it keeps beside that cast; this library does not depend on DDS.
//
//   cabin_hub::FlightPhase p = cabin_hub::FlightPhase::kCruise;
//   std::string_view name = cabin_hub::to_string(p);  // "cruise"
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace cabin_hub {

// Time on the hub's clock, milliseconds. The logic only subtracts times, so any epoch works.
using TimeMs = std::int64_t;

enum class FlightPhase : std::uint8_t {
  kBoarding = 0,
  kTaxiOut = 1,
  kTakeoff = 2,
  kClimb = 3,
  kCruise = 4,
  kDescent = 5,
  kApproach = 6,
  kLanding = 7,
  kTaxiIn = 8,
  kDeboarding = 9,
};
inline constexpr std::size_t kFlightPhaseCount = 10;
std::string_view to_string(FlightPhase phase);  // "boarding", "taxi_out", ...
std::optional<FlightPhase> parse_flight_phase(std::string_view text);

enum class LockoutReason : std::uint8_t {
  kNone = 0,
  kTaxi = 1,
  kTakeoff = 2,
  kLanding = 3,
  kTurbulence = 4,
  kEmergency = 5,
  kCrew = 6,
};
std::string_view to_string(LockoutReason reason);  // "none", "taxi", ...
std::optional<LockoutReason> parse_lockout_reason(std::string_view text);

// The outcome of an operation that can be refused: ok, or a sentence saying why not.
struct [[nodiscard]] Outcome {
  bool ok = true;
  std::string error;  // empty when ok
  static Outcome success() { return {}; }
  static Outcome failure(std::string why) { return {false, std::move(why)}; }
  explicit operator bool() const { return ok; }
};

}  // namespace cabin_hub
