// The hub's own enums (cabin-hub, no DDS) have the IDL enums' ordinals, so the hub process
// converts between them with a static_cast.
#include <gtest/gtest.h>

#include "cabinPubSubTypes.h"
#include "hub_core/profile_book.hpp"
#include "hub_core/types.hpp"

namespace {

template <typename A, typename B>
constexpr bool same_ordinal(A a, B b) {
  return static_cast<unsigned>(a) == static_cast<unsigned>(b);
}

using cabin_hub::FlightPhase;
using cabin_hub::LockoutReason;
static_assert(same_ordinal(FlightPhase::kBoarding, cabin::PHASE_BOARDING));
static_assert(same_ordinal(FlightPhase::kTaxiOut, cabin::PHASE_TAXI_OUT));
static_assert(same_ordinal(FlightPhase::kTakeoff, cabin::PHASE_TAKEOFF));
static_assert(same_ordinal(FlightPhase::kClimb, cabin::PHASE_CLIMB));
static_assert(same_ordinal(FlightPhase::kCruise, cabin::PHASE_CRUISE));
static_assert(same_ordinal(FlightPhase::kDescent, cabin::PHASE_DESCENT));
static_assert(same_ordinal(FlightPhase::kApproach, cabin::PHASE_APPROACH));
static_assert(same_ordinal(FlightPhase::kLanding, cabin::PHASE_LANDING));
static_assert(same_ordinal(FlightPhase::kTaxiIn, cabin::PHASE_TAXI_IN));
static_assert(same_ordinal(FlightPhase::kDeboarding, cabin::PHASE_DEBOARDING));
static_assert(same_ordinal(LockoutReason::kNone, cabin::LOCKOUT_NONE));
static_assert(same_ordinal(LockoutReason::kTaxi, cabin::LOCKOUT_TAXI));
static_assert(same_ordinal(LockoutReason::kTakeoff, cabin::LOCKOUT_TAKEOFF));
static_assert(same_ordinal(LockoutReason::kLanding, cabin::LOCKOUT_LANDING));
static_assert(same_ordinal(LockoutReason::kTurbulence, cabin::LOCKOUT_TURBULENCE));
static_assert(same_ordinal(LockoutReason::kEmergency, cabin::LOCKOUT_EMERGENCY));
static_assert(same_ordinal(LockoutReason::kCrew, cabin::LOCKOUT_CREW));
static_assert(same_ordinal(cabin_hub::IdealModel::kZenk, cabin::IDEAL_ZENK));
static_assert(same_ordinal(cabin_hub::IdealModel::kMergl, cabin::IDEAL_MERGL));

TEST(HubEnums, HaveTheIdlOrdinals) {
  EXPECT_EQ(cabin_hub::kFlightPhaseCount, static_cast<std::size_t>(cabin::PHASE_DEBOARDING) + 1);
}

}  // namespace
