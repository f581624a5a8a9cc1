#include "cabin_panel/panel_dds.hpp"

#include <optional>
#include <tuple>

#include "proto/dds.hpp"
#include "proto/samples.hpp"

namespace cabin_panel {
namespace {

// What the crew sees of a CabinState; the pressure figures move all the time and reach the page
// through the poll's trend.
auto crew_visible(const cabin::CabinState& s) {
  return std::make_tuple(s.phase(), s.lockout_active(), s.lockout_reason(), s.lockout_seq(),
                         s.cabin_pressure_valid(), s.depressurized(), s.seats_reporting(),
                         s.seats_pending(), s.hub_alarms());
}

}  // namespace

struct PanelDds::Impl {
  Impl(const PanelDdsOptions& o, std::function<void()> seat_changed,
       std::function<void()> cabin_changed)
      : on_change(std::move(seat_changed)),
        on_cabin_change(std::move(cabin_changed)),
        participant(
            {.domain_id = o.domain_id,
             .network = o.cabin_network ? proto::Network::kCabin : proto::Network::kLoopback,
             .name = o.name,
             .profiles_file = o.profiles_file,
             .role = proto::Role::kObserver,
             .seat_id = {},
             .security_dir = o.security_dir,
             .discovery = o.discovery}) {
    maps.emplace(
        participant,
        [this](const cabin::SeatPressureMap& m, const proto::SampleMeta&) { on_map(m); },
        [this](const std::string&) { rejected(); });
    statuses.emplace(
        participant, [this](const cabin::SeatStatus& s, const proto::SampleMeta&) { on_status(s); },
        [this](const std::string&) { rejected(); });
    states.emplace(
        participant, [this](const cabin::CabinState& s, const proto::SampleMeta&) { on_state(s); },
        [this](const std::string&) { rejected(); });
  }

  void on_state(const cabin::CabinState& s) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto seen = crew_visible(s);
      if (last_state == seen) return;
      last_state = seen;
      ++counts.cabin_changes;
    }
    on_cabin_change();
  }

  void on_map(const cabin::SeatPressureMap& m) {
    MapReading r{.seat = m.seat_id().to_string(),
                 .seq = m.sample_seq(),
                 .rows = m.rows(),
                 .cols = m.cols(),
                 .kpa = m.pressure_kpa(),
                 .agent_time_ms = m.agent_time_ms(),
                 .received_ms = proto::wall_clock_ms()};
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (live.put(std::move(r)) == PutResult::kKept) {
        ++counts.maps;
      } else {
        ++counts.rejected;
      }
    }
    on_change();
  }

  void on_status(const cabin::SeatStatus& s) {
    ComfortReading r{.seat = s.seat_id().to_string(),
                     .seq = s.sample_seq(),
                     .occupied = s.occupied(),
                     .brd_pct = s.brd_pct(),
                     .peak_kpa = s.peak_kpa(),
                     .contact_area_m2 = s.contact_area_m2(),
                     .region_share = s.region_share(),
                     .air_spring_kpa = s.air_spring_kpa(),
                     .learned_air_spring_kpa = s.learned_air_spring_kpa(),
                     .agent_time_ms = s.agent_time_ms(),
                     .received_ms = proto::wall_clock_ms()};
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (live.put(std::move(r)) == PutResult::kKept) {
        ++counts.statuses;
      } else {
        ++counts.rejected;
      }
    }
    on_change();
  }

  void rejected() {
    std::lock_guard<std::mutex> lock(mutex);
    ++counts.rejected;
  }

  std::function<void()> on_change;
  std::function<void()> on_cabin_change;
  mutable std::mutex mutex;  // the Fast DDS threads' and the server's
  std::optional<decltype(crew_visible(cabin::CabinState{}))> last_state;
  LiveSeats live{kMaxLiveSeats, thesis_regions()};
  PanelDdsCounters counts;
  proto::Participant participant;
  // Last: destroyed first, so no callback outlives what it uses.
  std::optional<proto::Subscriber<cabin::SeatPressureMap>> maps;
  std::optional<proto::Subscriber<cabin::SeatStatus>> statuses;
  std::optional<proto::Subscriber<cabin::CabinState>> states;
};

PanelDds::PanelDds(const PanelDdsOptions& options, std::function<void()> on_seat_change,
                   std::function<void()> on_cabin_change)
    : impl_(
          std::make_unique<Impl>(options, std::move(on_seat_change), std::move(on_cabin_change))) {}

PanelDds::~PanelDds() = default;

nlohmann::json PanelDds::seat_json(std::string_view seat, std::int64_t now_ms) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->live.seat_json(seat, now_ms);
}

std::uint64_t PanelDds::changes(std::string_view seat) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->live.changes(seat);
}

PanelDdsCounters PanelDds::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

bool PanelDds::secured() const { return impl_->participant.secured(); }

}  // namespace cabin_panel
