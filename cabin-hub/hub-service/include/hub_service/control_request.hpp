// The control protocol's requests (docs/cabin-hub.md), checked without a hub: one JSON object,
// {"cmd": ..., "actor": ..., "id": ..., <the command's keys>}, becomes a ControlRequest, or the
// failed Reply that says what is wrong with it. Hub::handle_request runs what this accepts.
//
//   auto parsed = cabin_hub::parse_control_request(json::parse(line, nullptr, false));
//   if (auto* bad = std::get_if<cabin_hub::Reply>(&parsed)) return answer(*bad);
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "hub_service/reply.hpp"

namespace cabin_hub {

enum class ControlCommand : std::uint8_t {
  kStatus,
  kPhase,
  kLockout,
  kAssign,
  kClear,
  kReset,
  kMaintain,
  kResetDepressurization,
  kErase,
  kManifest,
  kLoadProfiles,
  kImportCalibration,
};

// The fields a command uses; the others stay empty.
struct ControlRequest {
  ControlCommand command = ControlCommand::kStatus;
  std::string actor = "crew";             // 1..128 printable characters without spaces
  std::string phase{};                    // kPhase
  bool on = false;                        // kLockout
  std::string reason{};                   // kLockout (required when on)
  std::string seat{};                     // kAssign, kClear, kReset, kMaintain
  std::string passenger{};                // kAssign, kErase
  std::optional<std::string> model{};     // kAssign, when given and not empty
  std::optional<double> lumbar{};         // kAssign
  std::string kind{};                     // kMaintain
  std::vector<std::string> passengers{};  // kManifest
  nlohmann::json profiles{};              // kLoadProfiles: an array of objects, checked by the hub
  nlohmann::json set{};                   // kImportCalibration: an object, checked by the hub
};

// The request, or a Reply with RequestError::kBadRequest and the reason. Whether the hub can do
// it (a known seat, a legal phase change) is the Hub's to say.
std::variant<ControlRequest, Reply> parse_control_request(const nlohmann::json& request);

}  // namespace cabin_hub
