// The aircraft's end of the way down: what gate-sync hands the cabin hub, through the hub's own
// control socket (docs/cabin-hub.md), since the hub alone writes its SQLite file. Each request is
// one line the hub checks, audits and answers like a cabin-ctl request.
//
//   fleet::HubControl hub("/run/cabin-hub/cabin-hub-0.sock", "gate-sync", 5000);
//   auto erased = hub.erase("p-7f3a");      // queued in the hub, audited "erasure"
//   auto taken = hub.load_profiles(fetched);  // the manifest's profiles: assignment starts warm
//   auto stored = hub.import_calibration(set);  // a unit's set from another aircraft
//
//   auto round = fleet::sync_erasures(uplink, reader, hub);   // one round of the erasures
//   round->pending;   // asked of the hub, not yet seen gone from its file: the next round
//
// Errors: kUnreachable when no hub answers on the socket (tried again at the next round),
// kRefused when the hub says no (bad request, forbidden), kInternal for an answer that is not one.
#pragma once

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "fleet/cabin_reader.hpp"
#include "fleet/profiles_json.hpp"
#include "fleet/result.hpp"
#include "fleet/unit_calibrations.hpp"
#include "fleet/uplink.hpp"

namespace fleet {

class HubControl {
 public:
  HubControl(std::string socket_path, std::string actor, int timeout_ms)
      : socket_path_(std::move(socket_path)), actor_(std::move(actor)), timeout_ms_(timeout_ms) {}

  // {"cmd": "erase", "passenger": ...}: true when the hub held a profile for them.
  Result<bool> erase(const std::string& passenger_id);
  // {"cmd": "load_profiles", "profiles": [...]}, kProfilesPerRequest at a time: the manifest's
  // profiles from the ground into the hub's. Returns how many the hub took.
  Result<std::size_t> load_profiles(const ManifestProfiles& profiles);
  static constexpr std::size_t kProfilesPerRequest = 100;  // a request line stays < 64 KiB
  // {"cmd": "import_calibration", "set": {...}}: a unit's set measured on another aircraft, for
  // the hub to store under `hub_set_id`. Returns the hub's outcome ("queued", "duplicate",
  // "not_newer").
  Result<std::string> import_calibration(const UnitCalibration& set);

  const std::string& socket_path() const { return socket_path_; }

 private:
  std::string socket_path_;
  std::string actor_;
  int timeout_ms_;
};

// The way down for the next flight: the manifest (--manifest FILE, or else the crew's latest
// handed to the hub, `cabin-ctl manifest`), its passengers' profiles fetched from the ground, and
// written whole to --profiles-out when given, else handed to the hub (load_profiles). Nothing is
// done again until the manifest changes; a failure is tried again at the next step.
class ManifestDown {
 public:
  ManifestDown(std::string manifest_path, std::string profiles_path)
      : manifest_path_(std::move(manifest_path)), profiles_path_(std::move(profiles_path)) {}

  // A line for the log when profiles were brought down, "" when there was nothing new to do;
  // the error (naming the manifest's file or line) otherwise.
  Result<std::string> step(Uplink& uplink, CabinReader* reader, HubControl& hub);
  bool failed() const { return failed_; }

 private:
  std::string manifest_path_;
  std::string profiles_path_;
  std::string done_key_;  // the manifest (its text, or its audit row) last brought down
  bool failed_ = false;
};

struct UnitCalibrationRound {
  std::size_t offered = 0;    // sets the ground has of units installed here, from elsewhere
  std::size_t imported = 0;   // handed to the hub (it stores them behind its answer)
  std::size_t held = 0;       // the hub holds them already, or restores a set as recent
  std::size_t conflicts = 0;  // the hub holds another document under the id: kept
  std::vector<std::string> new_notes{};  // conflicts and unusable sets not reported before
};

// A unit's calibration set on the way down, once a period: the ground's sets of the units
// installed here (GET /v1/calibrations), planned against the hub's file
// (fleet::plan_unit_calibrations), the ones to import handed to the hub. A conflict is never
// handed over; it is reported once per process.
class UnitCalibrationsDown {
 public:
  Result<UnitCalibrationRound> step(Uplink& uplink, CabinReader& reader, HubControl& hub);

 private:
  std::set<std::string> reported_{};
};

struct ErasureRound {
  std::size_t requested = 0;  // pending for this aircraft on the ground
  std::size_t asked_hub = 0;  // held by the hub: asked to erase
  std::size_t confirmed = 0;  // seen gone from the hub's file and moved to done on the ground
  std::size_t pending = 0;    // still held by the hub after this round
};

// One round: the ground's pending erasures for this aircraft, the hub asked to erase the profiles
// its file still holds (fleet::plan_erasures), the others confirmed to the ground. A passenger is
// confirmed only once the hub's file no longer holds them: the hub writes behind its answer, so
// the file is read again after asking, and whatever is still there waits for the next round.
// The first failure ends the round and is returned; what was confirmed before it stays done.
Result<ErasureRound> sync_erasures(Uplink& uplink, CabinReader& reader, HubControl& hub);

}  // namespace fleet
