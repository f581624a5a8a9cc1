// seat-lab alas-bench: ALAS against the thesis's P controller, side by side in one run, over a
// population of simulated passengers, in simulated time. Comfort is judged on the simulator's
// TRUE pressure map (the controllers only see the measured one).
//
//   seat-lab alas-bench [--json] [--seeds N] [--control-s S] [--quick]
//   seat-lab alas-bench --pump-l-per-min 24        # what-if: a bigger compressor
//   seat-lab alas-bench --passenger m50 --recline 90 --posture upright --seed 2 --controller alas
//   --trace
//   seat-lab alas-bench --oracle-coarse-kpa 0.05    # the oracle on the exhaustive fine grid
//
// Each case is also put against its comfort oracle (lab/seat_oracle.hpp): the best cost the
// air-springs can give that passenger, posture and recline, and the shortest time the pump takes
// them there. ALAS is judged against the oracle over both air-springs; the thesis loop against
// the one over the shared pressure its link's coupled air-springs can hold.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <tuple>
#include <vector>

#include "commands.hpp"
#include "lab/closed_loop.hpp"
#include "lab/seat_oracle.hpp"

namespace lab {
namespace {

using seat_agent::ControlMode;

struct CaseResult {
  std::string passenger;
  double recline_deg = 0;
  std::string posture;
  std::uint64_t seed = 0;
  std::string controller;
  double brd_before = 0, brd_after = 0, brd_reduction_pct = 0;
  double peak_before = 0, peak_after = 0, sd_before = 0, sd_after = 0;
  double box_distance_before = 0, box_distance_after = 0;
  bool in_box_before = false, in_box_after = false;
  double settling_s = 0;
  double overshoot_kpa = 0;
  int crossings_after_settling = 0;
  bool oscillating = false;
  double compressor_on_s = 0;
  double max_cell_kpa = 0;  // the largest true cell pressure while controlling
  double final_gauge_kpa[2] = {0, 0};
  int searches = 0;  // ALAS: restarts of its outer loop (1 = the first search only)
  // Against the comfort oracle of this controller's actuation.
  double cost_before = 0, cost_after = 0;
  double oracle_brd = 0, oracle_brd_reduction_pct = 0, oracle_cost = 0, oracle_peak_kpa = 0;
  double oracle_gauge_kpa[2] = {0, 0};
  double min_fill_s = 0;
  bool min_fill_reached = true;
  std::optional<double> oracle_fraction;  // none: the oracle gains less than kMinOracleGainPct
  double settle_excess_s = 0;
};

struct Window {
  double brd = 0, peak = 0, sd = 0;
  seat_agent::RegionArray share{};
  int n = 0;
  void add(const sim::GroundTruth& t) {
    brd += t.metrics.brd_percent;
    peak += t.metrics.peak_kpa;
    sd += t.metrics.sd_kpa;
    for (std::size_t r = 0; r < share.size(); ++r) share[r] += t.region_share[r];
    ++n;
  }
  void finish() {
    brd /= n;
    peak /= n;
    sd /= n;
    for (double& s : share) s /= n;
  }
};

constexpr double kSettleS = 3.0;   // the passenger sits down and the foam settles, ALAS off
constexpr double kAverageS = 1.0;  // before/after values are means over this long
constexpr double kBandFraction = 0.02;
// One MPXHZ6130A count is 0.125 kPa: no loop can hold tighter than about that.
constexpr double kBandFloorKpa = 0.15;
// Below this BRD% reduction (in % of the start) the oracle has nothing to give: a fraction of it
// would be noise over noise, so the case has no oracle_fraction (counted apart).
constexpr double kMinOracleGainPct = 1.0;

void compare_with_oracle(const SeatOracle& o, CaseResult& r) {
  const seat_agent::ControllerConfig cost;
  r.cost_before =
      seat_agent::comfort_cost(cost, r.brd_before, r.box_distance_before, r.peak_before);
  r.cost_after = seat_agent::comfort_cost(cost, r.brd_after, r.box_distance_after, r.peak_after);
  r.oracle_brd = o.best.comfort.brd_percent;
  r.oracle_brd_reduction_pct =
      r.brd_before > 0 ? (r.brd_before - r.oracle_brd) / r.brd_before * 100.0 : 0.0;
  r.oracle_cost = o.best.cost;
  r.oracle_peak_kpa = o.best.comfort.peak_kpa;
  r.oracle_gauge_kpa[0] = o.best.gauge_kpa[0];
  r.oracle_gauge_kpa[1] = o.best.gauge_kpa[1];
  r.min_fill_s = o.fill.seconds;
  r.min_fill_reached = o.fill.reached;
  if (r.oracle_brd_reduction_pct >= kMinOracleGainPct) {
    r.oracle_fraction = r.brd_reduction_pct / r.oracle_brd_reduction_pct;
  }
  r.settle_excess_s = r.settling_s - r.min_fill_s;
}

CaseResult run_case(const ClosedLoopCase& c, std::uint64_t seed, ControlMode mode, double control_s,
                    const SeatOracle& oracle, bool trace) {
  if (trace) {
    std::printf(
        "oracle (%s): %4.2f/%4.2f kPa cost %6.2f brd %5.2f peak %5.2f, from %4.2f/%4.2f kPa "
        "(brd %5.2f) in %4.1f s%s; %d points\n",
        mode == ControlMode::kAuto ? "two air-springs" : "coupled", oracle.best.gauge_kpa[0],
        oracle.best.gauge_kpa[1], oracle.best.cost, oracle.best.comfort.brd_percent,
        oracle.best.comfort.peak_kpa, oracle.start_kpa[0], oracle.start_kpa[1],
        oracle.start.brd_percent, oracle.fill.seconds, oracle.fill.reached ? "" : " (not reached)",
        oracle.best.points_evaluated);
  }
  ClosedLoopSeat seat(c, seed);
  Window before;
  seat.run_s(kSettleS, [&](const LoopSample& s) {
    if (s.t_s > kSettleS - kAverageS) before.add(*s.truth);
  });
  before.finish();

  seat.controller().set_mode(mode);
  const double start_s = seat.time_s();
  std::vector<double> t, p;  // mean true air-spring gauge pressure over time
  Window after;
  CaseResult r;
  seat.run_s(control_s, [&](const LoopSample& s) {
    const double mean =
        0.5 * (s.truth->air_springs[0].gauge_kpa + s.truth->air_springs[1].gauge_kpa);
    t.push_back(s.t_s - start_s);
    p.push_back(mean);
    if (s.command.compressor_volts > 0) r.compressor_on_s += 1.0 / c.rate_hz;
    r.max_cell_kpa = std::max(r.max_cell_kpa, s.truth->metrics.peak_kpa);
    if (s.t_s - start_s > control_s - kAverageS) after.add(*s.truth);
    if (trace && t.size() % 5 == 1) {  // every 0.2 s at 25 Hz
      const auto& st = seat.controller().status();
      std::printf(
          "%6.2f %-9s tgt %4.2f/%4.2f sp %4.2f/%4.2f true %4.2f/%4.2f h %4.1f/%4.1f mm "
          "V %2d valves %02x cost %6.2f best %6.2f@%4.2f brd %5.2f (true %5.2f) peak %5.2f (true "
          "%5.2f)\n",
          s.t_s - start_s, std::string(seat_agent::to_string(st.phase)).c_str(), st.target_kpa[0],
          st.target_kpa[1], st.setpoint_kpa[0], st.setpoint_kpa[1],
          s.truth->air_springs[0].gauge_kpa, s.truth->air_springs[1].gauge_kpa,
          s.truth->air_springs[0].height_m * 1000, s.truth->air_springs[1].height_m * 1000,
          s.command.compressor_volts, s.command.valves, st.cost, st.best_cost,
          0.5 * (st.best_kpa[0] + st.best_kpa[1]), s.measured ? s.measured->brd_percent : 0.0,
          s.truth->metrics.brd_percent, s.measured ? s.measured->peak_kpa : 0.0,
          s.truth->metrics.peak_kpa);
    }
  });
  after.finish();

  r.passenger = c.passenger;
  r.recline_deg = c.recline_deg;
  r.posture = c.posture == sim::Posture::kUpright ? "upright" : "slouched";
  r.seed = seed;
  r.controller = mode == ControlMode::kAuto ? "alas" : "thesis_p";
  r.brd_before = before.brd;
  r.brd_after = after.brd;
  r.brd_reduction_pct = before.brd > 0 ? (before.brd - after.brd) / before.brd * 100.0 : 0.0;
  r.peak_before = before.peak;
  r.peak_after = after.peak;
  r.sd_before = before.sd;
  r.sd_after = after.sd;
  const auto box = seat_agent::zenk_2008_box();
  r.box_distance_before = seat_agent::fit_box(before.share, box).distance;
  r.box_distance_after = seat_agent::fit_box(after.share, box).distance;
  r.in_box_before = r.box_distance_before < 1e-6;
  r.in_box_after = r.box_distance_after < 1e-6;
  r.final_gauge_kpa[0] = seat.model().truth().air_springs[0].gauge_kpa;
  r.final_gauge_kpa[1] = seat.model().truth().air_springs[1].gauge_kpa;
  r.searches = seat.controller().status().searches;

  // Settling: the last time the pressure was outside final +- band.
  double final_kpa = 0;
  int n_final = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > control_s - kAverageS) {
      final_kpa += p[i];
      ++n_final;
    }
  }
  final_kpa /= std::max(1, n_final);
  const double band = std::max(kBandFraction * final_kpa, kBandFloorKpa);
  std::size_t settled_index = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::abs(p[i] - final_kpa) > band) settled_index = i + 1;
  }
  r.settling_s = settled_index < t.size() ? t[settled_index] : control_s;
  r.overshoot_kpa = std::max(0.0, *std::max_element(p.begin(), p.end()) - final_kpa);
  // Oscillation: swings through the final value by more than the band, after the first
  // approach to it (set-point crossings the inner loop could not stop).
  int side = 0;
  bool reached = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double e = p[i] - final_kpa;
    if (!reached) {
      reached = std::abs(e) <= band;
      continue;
    }
    const int now = e > band ? 1 : (e < -band ? -1 : 0);
    if (now != 0 && side != 0 && now != side) ++r.crossings_after_settling;
    if (now != 0) side = now;
  }
  r.oscillating = r.crossings_after_settling >= 4;
  compare_with_oracle(oracle, r);
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Nearest rank: the smallest value with at least `fraction` of the values at or below it.
double percentile(std::vector<double> v, double fraction) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

constexpr double kSettleExcessGoalS = 3.0;
constexpr double kWorseThanStartPct = 1.0;

// The summary's figures against the oracle.
nlohmann::json oracle_summary_of(const std::vector<CaseResult>& results,
                                 const std::string& controller) {
  std::vector<double> oracle_reduction, fraction, excess, min_fill;
  int no_gain = 0, within = 0, worse = 0, unreached = 0;
  for (const auto& r : results) {
    if (r.controller != controller) continue;
    oracle_reduction.push_back(r.oracle_brd_reduction_pct);
    if (r.oracle_fraction) {
      fraction.push_back(*r.oracle_fraction);
    } else {
      ++no_gain;
    }
    excess.push_back(r.settle_excess_s);
    within += r.settle_excess_s <= kSettleExcessGoalS;
    worse += r.brd_reduction_pct < -kWorseThanStartPct;
    min_fill.push_back(r.min_fill_s);
    unreached += !r.min_fill_reached;
  }
  return {{"oracle_brd_reduction_pct_median", median(oracle_reduction)},
          {"oracle_fraction_median", median(fraction)},
          {"oracle_fraction_min",
           fraction.empty() ? 0 : *std::min_element(fraction.begin(), fraction.end())},
          {"cases_oracle_no_gain", no_gain},
          {"min_fill_s_median", median(min_fill)},
          {"cases_min_fill_not_reached", unreached},
          {"settle_excess_s_median", median(excess)},
          {"settle_excess_s_p90", percentile(excess, 0.9)},
          {"cases_settle_excess_within_3_s", within},
          {"cases_worse_than_start_by_1_pct", worse}};
}

nlohmann::json summary_of(const std::vector<CaseResult>& results, const std::string& controller) {
  std::vector<double> reduction, settling, peak_after, sd_after;
  int oscillating = 0, in_box = 0, in_box_before = 0, cells_over_20 = 0, n = 0;
  double max_cell = 0, settling_max = 0, on_s = 0;
  for (const auto& r : results) {
    if (r.controller != controller) continue;
    ++n;
    reduction.push_back(r.brd_reduction_pct);
    settling.push_back(r.settling_s);
    settling_max = std::max(settling_max, r.settling_s);
    oscillating += r.oscillating;
    in_box += r.in_box_after;
    in_box_before += r.in_box_before;
    max_cell = std::max(max_cell, r.max_cell_kpa);
    cells_over_20 += r.max_cell_kpa > 20.0 && r.peak_before <= 20.0;
    on_s += r.compressor_on_s;
  }
  return {{"cases", n},
          {"brd_reduction_pct_median", median(reduction)},
          {"brd_reduction_pct_min",
           reduction.empty() ? 0 : *std::min_element(reduction.begin(), reduction.end())},
          {"settling_s_median", median(settling)},
          {"settling_s_max", settling_max},
          {"oscillating_cases", oscillating},
          {"cases_in_box", in_box},
          {"cases_in_box_before", in_box_before},
          {"max_cell_kpa", max_cell},
          {"cases_actuation_above_20_kpa", cells_over_20},
          {"compressor_on_s_mean", n ? on_s / n : 0.0}};
}

nlohmann::json summary_with_oracle(const std::vector<CaseResult>& results,
                                   const std::string& controller) {
  nlohmann::json s = summary_of(results, controller);
  s.update(oracle_summary_of(results, controller));
  return s;
}

nlohmann::json to_json(const CaseResult& r) {
  return {{"passenger", r.passenger},
          {"recline_deg", r.recline_deg},
          {"posture", r.posture},
          {"seed", r.seed},
          {"controller", r.controller},
          {"brd_before", r.brd_before},
          {"brd_after", r.brd_after},
          {"brd_reduction_pct", r.brd_reduction_pct},
          {"peak_before_kpa", r.peak_before},
          {"peak_after_kpa", r.peak_after},
          {"sd_before_kpa", r.sd_before},
          {"sd_after_kpa", r.sd_after},
          {"box_distance_before", r.box_distance_before},
          {"box_distance_after", r.box_distance_after},
          {"in_box_before", r.in_box_before},
          {"in_box_after", r.in_box_after},
          {"settling_s", r.settling_s},
          {"overshoot_kpa", r.overshoot_kpa},
          {"crossings_after_settling", r.crossings_after_settling},
          {"oscillating", r.oscillating},
          {"compressor_on_s", r.compressor_on_s},
          {"max_cell_kpa", r.max_cell_kpa},
          {"final_gauge_kpa", {r.final_gauge_kpa[0], r.final_gauge_kpa[1]}},
          {"searches", r.searches},
          {"cost_before", r.cost_before},
          {"cost_after", r.cost_after},
          {"oracle_brd", r.oracle_brd},
          {"oracle_brd_reduction_pct", r.oracle_brd_reduction_pct},
          {"oracle_cost", r.oracle_cost},
          {"oracle_peak_kpa", r.oracle_peak_kpa},
          {"oracle_gauge_kpa", {r.oracle_gauge_kpa[0], r.oracle_gauge_kpa[1]}},
          {"min_fill_s", r.min_fill_s},
          {"min_fill_reached", r.min_fill_reached},
          {"oracle_fraction",
           r.oracle_fraction ? nlohmann::json(*r.oracle_fraction) : nlohmann::json(nullptr)},
          {"settle_excess_s", r.settle_excess_s}};
}

struct Options {
  bool json = false;
  int seeds = 0;            // 0: 3, or 1 with --wide
  double control_s = 40.0;  // the simulated pump needs ~17 s from empty to 5.5 kPa
  bool quick = false;
  bool wide = false;
  bool trace = false;
  std::string passenger, posture, controller;
  double recline_deg = 0;
  int seed = 0;
  double pump_l_per_min = 0;
  OracleGrid oracle_grid;
};

// The cases swept: passengers x reclines x postures x seeds.
struct Population {
  std::vector<std::string> passengers{"f05", "m50", "m95"};
  std::vector<double> reclines{90, 100, 110, 120};
  std::vector<sim::Posture> postures{sim::Posture::kUpright, sim::Posture::kSlouched};
  int seeds = 3;
};

Population population_of(const Options& o) {
  Population pop;
  pop.seeds = o.seeds > 0 ? o.seeds : (o.wide ? 1 : 3);
  if (o.wide) {
    pop.passengers = {"f05", "f25", "f50", "f75", "f95", "m05", "m25", "m50", "m75", "m95"};
    pop.reclines = {90, 100, 105, 110, 115, 120};
  }
  if (o.quick) {
    pop.passengers = {"m50"};
    pop.reclines = {100};
    pop.postures = {sim::Posture::kUpright};
    pop.seeds = 1;
  }
  // One passenger or recline asked for: any preset and angle, not only the population's (a seat
  // from the main job, say).
  if (!o.passenger.empty()) pop.passengers = {o.passenger};
  if (o.recline_deg > 0) pop.reclines = {o.recline_deg};
  return pop;
}

// Whether --passenger, --recline, --posture and --seed leave this case in.
bool case_selected(const Options& o, const std::string& passenger, double recline,
                   sim::Posture posture, int seed) {
  return !(
      (!o.passenger.empty() && o.passenger != passenger) ||
      (o.recline_deg > 0 && o.recline_deg != recline) ||
      (!o.posture.empty() && (o.posture == "upright") != (posture == sim::Posture::kUpright)) ||
      (o.seed > 0 && o.seed != seed));
}

bool controller_selected(const Options& o, ControlMode mode) {
  return o.controller.empty() || (o.controller == "alas") == (mode == ControlMode::kAuto);
}

// The oracles of one passenger, recline and posture. The true map does not depend on the seed
// (it seeds only the sensors' noise and spread), so the seeds share them.
struct CaseOracles {
  SeatOracle independent;  // ALAS: both air-springs on their own
  SeatOracle coupled;      // the thesis link: one pressure for both
};

CaseOracles oracles_of(const ClosedLoopCase& c, const OracleGrid& grid) {
  ClosedLoopSeat seat(c, 1);
  seat.run_s(kSettleS);  // as run_case() starts control
  const seat_agent::ControllerConfig cost;
  return {seat_oracle(seat.model(), grid, cost, false),
          seat_oracle(seat.model(), grid, cost, true)};
}

// Every selected case, each with ALAS then the thesis P controller.
std::vector<CaseResult> run_population(const Options& o, const Population& pop) {
  std::vector<CaseResult> results;
  std::map<std::tuple<std::string, double, sim::Posture>, CaseOracles> oracles;
  for (const auto& passenger : pop.passengers) {
    for (const double recline : pop.reclines) {
      for (const auto posture : pop.postures) {
        for (int s = 1; s <= pop.seeds; ++s) {
          if (!case_selected(o, passenger, recline, posture, s)) continue;
          const ClosedLoopCase c{passenger, recline, posture, 25.0, o.pump_l_per_min};
          const auto key = std::make_tuple(passenger, recline, posture);
          if (!oracles.contains(key)) oracles.emplace(key, oracles_of(c, o.oracle_grid));
          const CaseOracles& oracle = oracles.at(key);
          for (const ControlMode mode : {ControlMode::kAuto, ControlMode::kThesisP}) {
            if (!controller_selected(o, mode)) continue;
            results.push_back(run_case(
                c, static_cast<std::uint64_t>(s), mode, o.control_s,
                mode == ControlMode::kAuto ? oracle.independent : oracle.coupled, o.trace));
          }
        }
      }
    }
  }
  return results;
}

void print_table(const std::vector<CaseResult>& results, const nlohmann::json& summary) {
  std::printf("%-5s %5s %-8s %4s %-8s %7s %7s %7s %6s %6s %6s %5s %4s %6s %5s %5s %6s\n", "pass",
              "recl", "posture", "seed", "ctrl", "brd0", "brd1", "red%", "peak1", "settle", "osc",
              "box", "on_s", "orac%", "frac", "fill", "excess");
  for (const auto& r : results) {
    std::printf(
        "%-5s %5.0f %-8s %4llu %-8s %7.2f %7.2f %7.1f %6.2f %6.1f %6d %5s %4.1f %6.1f %5.2f %5.1f "
        "%6.1f\n",
        r.passenger.c_str(), r.recline_deg, r.posture.c_str(),
        static_cast<unsigned long long>(r.seed), r.controller.c_str(), r.brd_before, r.brd_after,
        r.brd_reduction_pct, r.peak_after, r.settling_s, r.crossings_after_settling,
        r.in_box_after ? "in" : "out", r.compressor_on_s, r.oracle_brd_reduction_pct,
        r.oracle_fraction.value_or(std::nan("")), r.min_fill_s, r.settle_excess_s);
  }
  std::printf("\nsummary\n%s\n", summary.dump(2).c_str());
}

int run_alas_bench(const Options& o) {
  if (const auto problems = o.oracle_grid.validate(); !problems.empty()) {
    std::fprintf(stderr, "seat-lab alas-bench: --oracle-coarse-kpa / --oracle-fine-kpa: %s\n",
                 problems.front().c_str());
    return 2;
  }
  const std::vector<CaseResult> results = run_population(o, population_of(o));
  nlohmann::json summary = {{"alas", summary_with_oracle(results, "alas")},
                            {"thesis_p", summary_with_oracle(results, "thesis_p")}};
  if (o.json) {
    nlohmann::json cases = nlohmann::json::array();
    for (const auto& r : results) cases.push_back(to_json(r));
    std::cout << nlohmann::json{{"cases", cases}, {"summary", summary}}.dump() << '\n';
    return 0;
  }
  print_table(results, summary);
  return 0;
}

}  // namespace

std::pair<CLI::App*, Run> add_alas_bench_command(CLI::App& app) {
  auto options = std::make_shared<Options>();
  CLI::App* command =
      app.add_subcommand("alas-bench", "ALAS vs the thesis P controller over a population");
  command->add_flag("--json", options->json, "one JSON object: cases and summary");
  command
      ->add_option("--seeds", options->seeds,
                   "seeds per passenger/recline/posture (default 3; 1 with --wide)")
      ->check(CLI::Range(1, 20));
  command->add_option("--control-s", options->control_s, "seconds of closed loop per case")
      ->check(CLI::Range(5.0, 600.0));
  command->add_flag("--quick", options->quick, "m50 at 100 deg upright only (smoke test)");
  command->add_flag("--wide", options->wide,
                    "a wider population: f/m 05, 25, 50, 75, 95 x recline 90, 100, 105, 110, 115, "
                    "120 x both postures, 1 seed unless --seeds");
  command->add_option(
      "--passenger", options->passenger,
      "only this passenger: the population's f05, m50, m95 or any preset (f50, m75, ...)");
  command->add_option("--recline", options->recline_deg, "only this recline [deg], 90..125")
      ->check(CLI::Range(90.0, 125.0));
  command->add_option("--posture", options->posture, "only this posture")
      ->check(CLI::IsMember({"upright", "slouched"}));
  command->add_option("--seed", options->seed, "only this seed");
  command->add_option("--controller", options->controller, "only this controller")
      ->check(CLI::IsMember({"alas", "thesis_p"}));
  command
      ->add_option("--pump-l-per-min", options->pump_l_per_min,
                   "what-if: the compressor's free flow at 15 V [L/min] (default: the "
                   "simulator's, 12)")
      ->check(CLI::Range(1.0, 200.0));
  command
      ->add_option("--oracle-fine-kpa", options->oracle_grid.fine_step_kpa,
                   "the oracle's fine grid step [kPa] (default 0.05)")
      ->check(CLI::Range(0.005, 1.0));
  command
      ->add_option("--oracle-coarse-kpa", options->oracle_grid.coarse_step_kpa,
                   "the oracle's coarse grid step [kPa], a multiple of the fine one (default "
                   "0.25; equal to the fine step: the exhaustive fine grid)")
      ->check(CLI::Range(0.005, 2.0));
  command->add_flag("--trace", options->trace,
                    "print each case's loop every 0.2 s (phase, set-points, pressures, cost)");
  return {command, [options] { return run_alas_bench(*options); }};
}

}  // namespace lab
