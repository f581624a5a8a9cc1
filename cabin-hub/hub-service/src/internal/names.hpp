// The names the hub gives the IDL's enums in its JSON (status, audit details, replies, logs),
// and the storage kinds they map to. Private to cabin_hub_service.
//
//   detail["faults"] = detail::fault_names(status.faults());  // ["board_link", "leak"]
//   if (auto kind = detail::parse_procedure("zero_check")) command.maintenance(*kind);
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "cabinPubSubTypes.h"
#include "storage/cabin_store.hpp"

namespace cabin_hub::detail {

// The names of the set bits of a fault mask, in the IDL's bit order.
nlohmann::json fault_names(std::uint32_t bits);
std::string_view mode_name(cabin::SeatMode mode);        // "auto", "locked", ...
std::string_view command_name(cabin::CommandKind kind);  // "assign_passenger", ...
storage::MaintenanceKind to_storage(cabin::MaintenanceKind kind);
// A procedure cabin-ctl may start: "precondition", "normalize", "recalibrate",
// "zero_check" (the IDL's names); std::nullopt for anything else, faults and findings included.
std::optional<cabin::MaintenanceKind> parse_procedure(std::string_view text);

}  // namespace cabin_hub::detail
