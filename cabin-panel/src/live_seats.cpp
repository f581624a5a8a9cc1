#include "cabin_panel/live_seats.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace cabin_panel {

using nlohmann::json;

namespace {

constexpr const char* kRegionNames[kRegionCount] = {"A1", "A2", "A3", "A4", "A5"};

// Two decimals are finer than the mat resolves (an FSR reads to ~0.1 kPa) and keep a 72-cell
// map near 400 bytes.
double centi(double v) { return std::isfinite(v) ? std::round(v * 100.0) / 100.0 : 0.0; }

std::int64_t age_ms(std::int64_t now_ms, std::int64_t received_ms) {
  return std::max<std::int64_t>(0, now_ms - received_ms);
}

json map_json(const MapReading& m, const MatRegions& regions, std::int64_t now_ms) {
  json kpa = json::array();
  double max_kpa = 0;
  for (float v : m.kpa) {
    kpa.push_back(centi(v));
    if (std::isfinite(v)) max_kpa = std::max(max_kpa, static_cast<double>(v));
  }
  json out = {{"rows", m.rows},
              {"cols", m.cols},
              {"kpa", kpa},
              {"max_kpa", centi(max_kpa)},
              {"sample_seq", m.seq},
              {"agent_time_ms", m.agent_time_ms},
              {"age_ms", age_ms(now_ms, m.received_ms)}};
  if (regions.rows == m.rows && regions.cols == m.cols && !regions.cells.empty()) {
    out["regions"] = regions.cells;
    out["mat"] = regions.mat;
  }
  return out;
}

json comfort_json(const ComfortReading& c, std::int64_t now_ms) {
  json shares = json::object();
  for (std::size_t i = 0; i < kRegionCount; ++i) {
    shares[kRegionNames[i]] = std::round(c.region_share[i] * 1e4) / 1e4;
  }
  const auto springs = [](const std::array<float, 2>& a) {
    return json{{"lower", centi(a[0])}, {"upper", centi(a[1])}};
  };
  return {{"occupied", c.occupied},
          {"brd_pct", centi(c.brd_pct)},
          {"peak_kpa", centi(c.peak_kpa)},
          {"contact_area_m2", std::round(c.contact_area_m2 * 1e4) / 1e4},
          {"region_share", shares},
          {"air_spring_kpa", springs(c.air_spring_kpa)},
          {"learned_air_spring_kpa", springs(c.learned_air_spring_kpa)},
          {"sample_seq", c.seq},
          {"agent_time_ms", c.agent_time_ms},
          {"age_ms", age_ms(now_ms, c.received_ms)}};
}

}  // namespace

MatRegions thesis_regions() {
  // Rows from the bottom (lumbar end), as config/mats/thesis.json places its sensors: A5 lumbar
  // in the middle of rows 0-4, A4 mid back in rows 5-9, A2 and A3 the sides, A1 the top rows.
  constexpr int kRows = 12;
  constexpr int kCols = 6;
  MatRegions r{.mat = "thesis-g5000-backrest", .rows = kRows, .cols = kCols, .cells = {}};
  for (int row = 0; row < kRows; ++row) {
    for (int col = 0; col < kCols; ++col) {
      std::string cell;
      if (row >= 10) {
        cell = "A1";
      } else if (col == 0) {
        cell = "A2";
      } else if (col == kCols - 1) {
        cell = "A3";
      } else {
        cell = row >= 5 ? "A4" : "A5";
      }
      r.cells.push_back(cell);
    }
  }
  return r;
}

LiveSeats::LiveSeats(std::size_t max_seats, MatRegions regions)
    : max_seats_(max_seats), regions_(std::move(regions)) {}

LiveSeats::Seat* LiveSeats::slot(const std::string& seat) {
  const auto it = seats_.find(seat);
  if (it != seats_.end()) return &it->second;
  if (seats_.size() >= max_seats_) return nullptr;
  return &seats_[seat];
}

PutResult LiveSeats::put(MapReading reading) {
  const std::size_t cells = static_cast<std::size_t>(std::max(0, reading.rows)) *
                            static_cast<std::size_t>(std::max(0, reading.cols));
  if (reading.rows <= 0 || reading.cols <= 0 || cells > kMapCellsMax ||
      reading.kpa.size() != cells) {
    ++refused_;
    return PutResult::kBadShape;
  }
  Seat* s = slot(reading.seat);
  if (s == nullptr) {
    ++refused_;
    return PutResult::kFull;
  }
  s->map = std::move(reading);
  ++s->changes;
  return PutResult::kKept;
}

PutResult LiveSeats::put(ComfortReading reading) {
  Seat* s = slot(reading.seat);
  if (s == nullptr) {
    ++refused_;
    return PutResult::kFull;
  }
  s->comfort = std::move(reading);
  ++s->changes;
  return PutResult::kKept;
}

json LiveSeats::seat_json(std::string_view seat, std::int64_t now_ms) const {
  json out = json::object();
  const auto it = seats_.find(seat);
  if (it == seats_.end()) return out;
  if (it->second.map) out["pressure_map"] = map_json(*it->second.map, regions_, now_ms);
  if (it->second.comfort) out["comfort"] = comfort_json(*it->second.comfort, now_ms);
  return out;
}

std::uint64_t LiveSeats::changes(std::string_view seat) const {
  const auto it = seats_.find(seat);
  return it == seats_.end() ? 0 : it->second.changes;
}

}  // namespace cabin_panel
