// What only the seats publish, kept for the seat detail: each seat's latest pressure map
// (SeatPressureMap) and comfort figures (SeatStatus: BRD%, load share of each backrest region,
// the air-springs), the latest of each per seat. Bounded: at most max_seats seats, each one map
// of at most kMapCellsMax cells; a reading of a seat beyond that is refused and counted. Pure:
// fed by values (the DDS reader is a thin adapter, panel_dds.hpp) and a clock for the ages.
//
//   cabin_panel::LiveSeats live(256, cabin_panel::thesis_regions());
//   live.put(cabin_panel::MapReading{.seat = "14C", .seq = 7, .rows = 12, .cols = 6, ...});
//   nlohmann::json extra = live.seat_json("14C", now_ms);  // {"pressure_map": ..., "comfort": ...}
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cabin_panel {

inline constexpr std::size_t kMapCellsMax = 1024;  // cabin.idl MAP_CELLS_MAX
inline constexpr std::size_t kRegionCount = 5;     // backrest regions A1..A5
inline constexpr std::size_t kMaxLiveSeats = 256;  // a wide-body cabin and then some

// One SeatPressureMap: row 0 = bottom (lumbar end), col 0 = passenger's left, row-major.
struct MapReading {
  std::string seat;
  std::uint64_t seq = 0;           // [count] the seat's sample_seq
  int rows = 0;                    // [count]
  int cols = 0;                    // [count]
  std::vector<float> kpa;          // [kPa] contact pressure, rows * cols values
  std::int64_t agent_time_ms = 0;  // [ms since epoch, seat clock]
  std::int64_t received_ms = 0;    // [ms since epoch, panel clock]
};

// The comfort part of one SeatStatus.
struct ComfortReading {
  std::string seat;
  std::uint64_t seq = 0;  // [count] the seat's sample_seq
  bool occupied = false;
  float brd_pct = 0;                               // [%] thesis Eq. 3-37
  float peak_kpa = 0;                              // [kPa]
  float contact_area_m2 = 0;                       // [m^2]
  std::array<float, kRegionCount> region_share{};  // [fraction 0..1] A1..A5
  std::array<float, 2> air_spring_kpa{};           // [kPa gauge] lower, upper
  std::array<float, 2> learned_air_spring_kpa{};   // [kPa gauge] lower, upper
  std::int64_t agent_time_ms = 0;                  // [ms since epoch, seat clock]
  std::int64_t received_ms = 0;                    // [ms since epoch, panel clock]
};

// Which backrest region each cell of a mat belongs to ("A1".."A5", "" where no sensor sits),
// row-major as the map; the map's regions are given only when its shape is the mat's.
struct MatRegions {
  std::string mat;  // its name
  int rows = 0;
  int cols = 0;
  std::vector<std::string> cells;
};
// The thesis mat's (12 x 6, config/mats/thesis.json; thesis Table 3-2).
MatRegions thesis_regions();

enum class PutResult : std::uint8_t { kKept, kBadShape, kFull };

class LiveSeats {
 public:
  explicit LiveSeats(std::size_t max_seats = kMaxLiveSeats, MatRegions regions = {});

  PutResult put(MapReading reading);
  PutResult put(ComfortReading reading);
  // What the seat has published, to merge into its detail: "pressure_map" {rows, cols, kpa,
  // max_kpa, sample_seq, agent_time_ms, age_ms, regions?, mat?} and "comfort" {brd_pct,
  // peak_kpa, contact_area_m2, region_share {A1..A5}, air_spring_kpa {lower, upper},
  // learned_air_spring_kpa, occupied, sample_seq, age_ms}; each only once it has arrived.
  nlohmann::json seat_json(std::string_view seat, std::int64_t now_ms) const;
  // +1 for every reading kept for this seat: a live client sends the seat again when it moves.
  std::uint64_t changes(std::string_view seat) const;
  std::size_t seats() const { return seats_.size(); }
  std::uint64_t refused() const { return refused_; }

 private:
  struct Seat {
    std::optional<MapReading> map;
    std::optional<ComfortReading> comfort;
    std::uint64_t changes = 0;
  };
  Seat* slot(const std::string& seat);

  std::size_t max_seats_;
  MatRegions regions_;
  std::map<std::string, Seat, std::less<>> seats_;
  std::uint64_t refused_ = 0;
};

}  // namespace cabin_panel
