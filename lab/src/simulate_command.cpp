// seat-lab simulate --passenger m50 --recline 100 [--posture upright|slouched]
//                   [--air-spring-kpa P1,P2] [--seed N] [--settle-s S] [--json]
//                   [--sweep-kpa FROM:TO:STEP] [--matrix]
// Seats a simulated passenger, lets the sensors settle, and prints the true pressure map (kPa,
// 12 rows x 6 columns, row 0 at the bottom), its BRD%, peak, mean, SD, contact area and region
// shares, the air-springs, and the raw readings a board would send. --sweep-kpa prints BRD% and
// the lumbar share against the air-spring gauge pressure (both air-springs) as a table instead;
// --matrix prints only the true map, 12 lines of 6 kPa values, top row first (for plotting).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "firmware_bridge/electrical.hpp"
#include "sim/seat_model.hpp"

namespace lab {
namespace {

std::vector<double> parse_list(const std::string& text, char separator, std::size_t count,
                               const std::string& what) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, separator)) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::runtime_error(what + ": not a number: '" + item + "'");
    }
  }
  if (values.size() != count) {
    throw std::runtime_error(what + ": expected " + std::to_string(count) + " numbers, got '" +
                             text + "'");
  }
  return values;
}

struct Options {
  std::string passenger = "m50";
  double recline_deg = 100;
  std::string posture = "upright";
  std::string air_spring_kpa;
  std::string sweep;
  std::uint64_t seed = 1;
  double settle_s = 0.5;
  double air_spring_height_mm = 0;  // 0: the thesis's 30 mm
  bool json = false;
  bool matrix = false;
};

sim::SeatConfig seat_config(const Options& o) {
  sim::SeatConfig config;
  config.passenger = sim::Passenger::preset(o.passenger);
  config.recline_deg = o.recline_deg;
  config.posture = o.posture == "slouched" ? sim::Posture::kSlouched : sim::Posture::kUpright;
  if (o.air_spring_height_mm > 0) {
    config.pneumatics.max_height_m = o.air_spring_height_mm / 1000.0;
  }
  return config;
}

// --sweep-kpa: both air-springs held at each pressure in turn, one line of metrics each.
int print_sweep(const Options& o, const sim::SeatConfig& config) {
  const auto s = parse_list(o.sweep, ':', 3, "--sweep-kpa");
  if (!(s[2] > 0) || s[1] < s[0])
    throw std::runtime_error("--sweep-kpa: need FROM <= TO and STEP > 0");
  sim::SeatModel seat(config, o.seed);
  std::printf(
      "# passenger %s, recline %.1f deg: gauge_kpa brd_percent peak_kpa sd_kpa lumbar_share\n",
      o.passenger.c_str(), o.recline_deg);
  const int n = static_cast<int>((s[1] - s[0]) / s[2] + 1e-9);
  for (int i = 0; i <= n; ++i) {
    const double kpa = s[0] + i * s[2];
    seat.set_air_spring_gauge_kpa(0, kpa);
    seat.set_air_spring_gauge_kpa(1, kpa);
    const auto& t = seat.truth();
    std::printf("%.3f %.3f %.3f %.3f %.4f\n", kpa, t.metrics.brd_percent, t.metrics.peak_kpa,
                t.metrics.sd_kpa, t.region_share[static_cast<std::size_t>(mat::Region::kA5)]);
  }
  return 0;
}

double grid_kpa(const sim::GroundTruth& t, int row, int col) {
  return t.pressure_grid_kpa[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)];
}

// --matrix: the true map only, top row first.
void print_matrix(const sim::GroundTruth& t, const mat::MatSpec& spec) {
  for (int r = spec.rows - 1; r >= 0; --r) {
    for (int c = 0; c < spec.cols; ++c) std::printf("%s%.3f", c ? " " : "", grid_kpa(t, r, c));
    std::printf("\n");
  }
}

void print_report(const Options& o, const sim::GroundTruth& t, const mat::MatSpec& spec) {
  std::printf("passenger %s, recline %.1f deg (pan %.1f deg), %s; backrest load %.1f N\n",
              o.passenger.c_str(), t.recline_deg, t.pan_angle_deg, o.posture.c_str(),
              t.backrest_load_n);
  std::printf("true pressure, kPa (top row first):\n");
  for (int r = spec.rows - 1; r >= 0; --r) {
    for (int c = 0; c < spec.cols; ++c) std::printf("%7.2f", grid_kpa(t, r, c));
    std::printf("\n");
  }
  std::printf(
      "BRD%% %.2f, peak %.2f kPa, mean %.2f kPa, SD %.2f kPa, %d active, contact %.4f m^2\n",
      t.metrics.brd_percent, t.metrics.peak_kpa, t.metrics.mean_kpa, t.metrics.sd_kpa,
      t.metrics.active_elements, t.metrics.contact_area_m2);
  std::printf("shares A1 %.3f A2 %.3f A3 %.3f A4 %.3f A5 %.3f\n", t.region_share[0],
              t.region_share[1], t.region_share[2], t.region_share[3], t.region_share[4]);
  for (int k = 0; k < 2; ++k) {
    const auto& a = t.air_springs[static_cast<std::size_t>(k)];
    std::printf("air-spring %d: %.2f kPa gauge, height %.1f mm, %.2f L, load %.1f N\n", k + 1,
                a.gauge_kpa, a.height_m * 1000, a.volume_m3 * 1000, a.load_n);
  }
}

nlohmann::json truth_json(const Options& o, const sim::GroundTruth& t, const mat::MatSpec& spec) {
  nlohmann::json out;
  out["passenger"] = o.passenger;
  out["recline_deg"] = t.recline_deg;
  out["pan_angle_deg"] = t.pan_angle_deg;
  out["posture"] = o.posture;
  out["seed"] = o.seed;
  out["backrest_load_n"] = t.backrest_load_n;
  out["mat_load_n"] = t.mat_load_n;
  nlohmann::json grid = nlohmann::json::array();
  for (int r = 0; r < spec.rows; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < spec.cols; ++c) row.push_back(grid_kpa(t, r, c));
    grid.push_back(row);
  }
  out["true_pressure_kpa"] = grid;  // [row][col], row 0 at the bottom
  out["true_pressure_kpa_by_sensor_id"] = t.pressure_kpa;
  out["brd_percent"] = t.metrics.brd_percent;
  out["peak_kpa"] = t.metrics.peak_kpa;
  out["mean_kpa"] = t.metrics.mean_kpa;
  out["sd_kpa"] = t.metrics.sd_kpa;
  out["active_elements"] = t.metrics.active_elements;
  out["contact_area_m2"] = t.metrics.contact_area_m2;
  for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
    out["region_share"][std::string(mat::to_string(static_cast<mat::Region>(r)))] =
        t.region_share[r];
  }
  for (int k = 0; k < 2; ++k) {
    const auto& a = t.air_springs[static_cast<std::size_t>(k)];
    out["air_springs"].push_back({{"gauge_kpa", a.gauge_kpa},
                                  {"height_m", a.height_m},
                                  {"volume_m3", a.volume_m3},
                                  {"load_n", a.load_n}});
  }
  out["cabin_kpa"] = t.cabin_kpa;
  return out;
}

nlohmann::json raw_json(const sim::RawSample& raw) {
  nlohmann::json out;
  out["fsr_adc"] = raw.fsr_adc;
  std::vector<double> g;
  for (const auto adc : raw.fsr_adc) g.push_back(firmware_bridge::conductance_us_from_adc(adc));
  out["conductance_us"] = g;
  out["pressure_adc"] = raw.pressure_adc;
  out["supply_adc"] = raw.supply_adc;
  return out;
}

int run_simulate(const Options& o) {
  sim::SeatConfig config = seat_config(o);
  if (!o.sweep.empty()) return print_sweep(o, config);
  if (!o.air_spring_kpa.empty()) {
    const auto p = parse_list(o.air_spring_kpa, ',', 2, "--air-spring-kpa");
    config.initial_gauge_kpa = {p[0], p[1]};
  }
  sim::SeatModel seat(config, o.seed);
  // Hold the air-springs closed while the sensors settle.
  constexpr double kFrameS = 0.04;
  const int frames = static_cast<int>(o.settle_s / kFrameS);
  for (int i = 0; i < frames; ++i) seat.step(kFrameS, {});
  const sim::GroundTruth& t = seat.truth();
  const sim::RawSample raw = seat.sample();
  const auto& spec = seat.config().mat;
  if (o.matrix) {
    print_matrix(t, spec);
  } else if (!o.json) {
    print_report(o, t, spec);
  } else {
    nlohmann::json out = truth_json(o, t, spec);
    out["raw"] = raw_json(raw);
    std::printf("%s\n", out.dump(2).c_str());
  }
  return 0;
}

}  // namespace

std::pair<CLI::App*, Run> add_simulate_command(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("simulate", "the simulated seat's true map and raw readings");
  cmd->add_option("--passenger", o->passenger, "f05, m50, m95, ... (sex and percentile)");
  cmd->add_option("--recline", o->recline_deg, "backrest recline, deg")
      ->check(CLI::Range(90.0, 125.0));
  cmd->add_option("--posture", o->posture, "upright or slouched")
      ->check(CLI::IsMember({"upright", "slouched"}));
  cmd->add_option("--air-spring-kpa", o->air_spring_kpa, "gauge pressures P1,P2 (lower, upper)");
  cmd->add_option("--sweep-kpa", o->sweep, "FROM:TO:STEP: BRD% against both air-springs' pressure");
  cmd->add_option("--seed", o->seed, "noise seed");
  cmd->add_option("--settle-s", o->settle_s, "simulated seconds before the readings")
      ->check(CLI::Range(0.0, 600.0));
  cmd->add_option("--air-spring-height-mm", o->air_spring_height_mm,
                  "what-if: the air-springs' greatest height (default: the thesis's 30 mm)")
      ->check(CLI::Range(5.0, 100.0));
  cmd->add_flag("--json", o->json, "print JSON");
  cmd->add_flag("--matrix", o->matrix, "print only the true map (kPa), top row first");
  return {cmd, [o]() -> int { return run_simulate(*o); }};
}

}  // namespace lab
