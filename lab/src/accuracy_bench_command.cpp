// seat-lab accuracy-bench: the pipeline's per-sensor pressure against the simulator's TRUE
// pressure over a population sweep (passengers f05/m50/m95 x recline x seeds, plus uniform rig
// loads), with each compensation step off and on side by side, in one run.
// Maintenance (preconditioning, recalibration, normalization, zero check) runs first on each
// seat's own sensors with the simulated rig, then the passenger sits down.
//
//   seat-lab accuracy-bench [--json] [--seeds N] [--hold-s S] [--unit-spread X] [--quick]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "maintenance/maintenance.hpp"
#include "rig_driver.hpp"
#include "sensing/metrics.hpp"
#include "sensing/pressure_pipeline.hpp"
#include "sim/seat_model.hpp"

namespace lab {
namespace {

struct Stats {
  double sum = 0, max = 0;
  std::size_t n = 0;
  std::vector<double> all;
  void add(double v) {
    sum += v;
    max = std::max(max, v);
    ++n;
    all.push_back(v);
  }
  double mean() const { return n ? sum / static_cast<double>(n) : NAN; }
  double p95() const {
    if (all.empty()) return NAN;
    std::vector<double> s = all;
    const std::size_t k = static_cast<std::size_t>(0.95 * static_cast<double>(s.size() - 1));
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    return s[k];
  }
  nlohmann::json to_json() const {
    return {{"mean", mean()}, {"p95", p95()}, {"max", n ? max : NAN}, {"n", n}};
  }
};

struct VariantStats {
  Stats seat_in, seat_all, region_pp, rig;
  std::size_t excluded = 0;
};

struct VariantDef {
  std::string name;
  std::string calibration;  // raw | thesis | norm | norm-mean | recal
  bool creep = true;
};

const std::vector<VariantDef> kVariants = {
    {"no normalization (gains 1)", "raw", true},
    {"thesis default gains (Table A-0-1)", "thesis", true},
    {"thesis default, creep gate off", "thesis", false},
    {"normalization fitted, f_mean ref", "norm-mean", true},
    {"normalization fitted (rig load)", "norm", true},
    {"normalization fitted, creep off", "norm", false},
    {"recalibrated + reassigned + norm", "recal", true},
};

constexpr double kRestS = 120.0;
constexpr double kFrameS = 0.04;  // 25 Hz, the thesis's control rate
constexpr double kSettleS = 5.0;  // seated before the first sample counts

// The normalization's load points; the seat error is also given inside their range.
const std::vector<double> kLoadPointsN{0.5, 1.57, 5.0};

struct Options {
  bool json = false, quick = false;
  int seeds = 2;
  double hold_s = 60.0;
  double unit_spread = 0.15;
};

// Who sits down, how often, and the uniform loads the rig checks in between.
struct Population {
  std::vector<std::string> passengers{"f05", "m50", "m95"};
  std::vector<double> reclines{95.0, 105.0, 115.0};
  int seeds = 2;
  double hold_s = 60.0;
  std::vector<double> rig_loads{0.8, 2.5, 4.0};
};

Population population_of(const Options& o) {
  Population pop;
  pop.seeds = o.seeds;
  pop.hold_s = o.hold_s;
  if (o.quick) {
    pop.passengers = {"m50"};
    pop.reclines = {105.0};
    pop.seeds = 1;
    pop.hold_s = 20.0;
  }
  return pop;
}

struct Unit {
  std::string name;
  mat::MatSpec spec;
};

std::vector<Unit> mat_units(const mat::MatSpec& thesis, double unit_spread) {
  return {{"thesis unit (true gains = Table A-0-1)", thesis},
          {"unit B (true gains spread " + std::to_string(unit_spread).substr(0, 4) + ")",
           sim::make_mat_unit(thesis, unit_spread, 11)}};
}

// What maintenance on the empty seat leaves: the fitted calibrations, and each procedure's record
// in the order they ran.
struct MaintenanceResult {
  seat_agent::CalibrationSet norm, norm_recal, norm_mean;
  std::vector<seat_agent::MaintenanceRecord> records;
};

MaintenanceResult run_maintenance(sim::CalibrationRig& rig, const mat::MatSpec& thesis,
                                  const seat_agent::CalibrationSet& thesis_cal) {
  seat_agent::PreconditioningProcedure pre(thesis_cal.sensor_count(), {});
  run_on_rig(pre, rig);
  seat_agent::RecalibrationProcedure recal(
      thesis_cal, seat_agent::RecalibrationProcedure::reference_sensors(thesis), {});
  run_on_rig(recal, rig);
  // Rest unloaded so the creep of the long recalibration recovers (4x faster than it builds,
  // tau 30 s) before the gains are taken.
  rig.release();
  const double rest_until_s = rig.time_s() + kRestS;
  while (rig.time_s() < rest_until_s) rig.step(kFrameS);
  seat_agent::NormalizationOptions nopt;
  nopt.load_points_n = kLoadPointsN;
  seat_agent::NormalizationProcedure norm(thesis_cal, nopt);
  run_on_rig(norm, rig);
  seat_agent::NormalizationProcedure norm_recal(recal.calibration(), nopt);
  run_on_rig(norm_recal, rig);
  nopt.reference = seat_agent::NormalizationOptions::Reference::kMatMean;
  seat_agent::NormalizationProcedure norm_mean(thesis_cal, nopt);
  run_on_rig(norm_mean, rig);
  seat_agent::ZeroCheckProcedure zero(thesis_cal.sensor_count(), {});
  run_on_rig(zero, rig);
  MaintenanceResult result{
      norm.calibration(), norm_recal.calibration(), norm_mean.calibration(), {}};
  for (const seat_agent::MaintenanceProcedure* p :
       std::initializer_list<const seat_agent::MaintenanceProcedure*>{
           &pre, &recal, &norm, &norm_recal, &norm_mean, &zero}) {
    result.records.push_back(p->record());
  }
  return result;
}

nlohmann::json maintenance_json(const std::string& unit_name,
                                const seat_agent::MaintenanceRecord& record) {
  return {{"unit", unit_name},
          {"kind", seat_agent::to_string(record.kind)},
          {"passed", record.passed},
          {"duration_s", record.duration_ms() / 1000.0},
          {"summary", record.summary}};
}

using Pipelines = std::vector<std::unique_ptr<seat_agent::PressurePipeline>>;

// One pipeline per variant, each with its calibration and creep gate.
Pipelines make_pipelines(const mat::MatSpec& thesis, const seat_agent::CalibrationSet& thesis_cal,
                         const MaintenanceResult& maintenance) {
  Pipelines pipes;
  for (const VariantDef& v : kVariants) {
    seat_agent::CalibrationSet cal = thesis_cal;
    if (v.calibration == "raw") {
      std::fill(cal.gains.begin(), cal.gains.end(), 1.0);
    } else if (v.calibration == "norm") {
      cal = maintenance.norm;
    } else if (v.calibration == "norm-mean") {
      cal = maintenance.norm_mean;
    } else if (v.calibration == "recal") {
      cal = maintenance.norm_recal;
    }
    seat_agent::SensingConfig sc;
    sc.creep.enabled = v.creep;
    pipes.push_back(std::make_unique<seat_agent::PressurePipeline>(thesis, std::move(cal), sc));
  }
  return pipes;
}

// Uniform rig loads between the load points: each sensor's force error, percent.
void measure_rig_loads(sim::CalibrationRig& rig, const std::vector<double>& rig_loads,
                       std::size_t sensor_count, Pipelines& pipes, std::vector<VariantStats>& vs) {
  for (double load : rig_loads) {
    rig.set_uniform_load(load);
    for (auto& p : pipes) p->reset();
    for (int k = 0; k < 50; ++k) {
      const auto& f = rig.step(kFrameS);
      for (auto& p : pipes) p->process(f, rig.time_ms());
    }
    for (std::size_t v = 0; v < pipes.size(); ++v) {
      const auto& map = pipes[v]->map();
      for (std::size_t i = 0; i < sensor_count; ++i) {
        if (std::isfinite(map.force_n[i])) {
          vs[v].rig.add(std::abs(map.force_n[i] - load) / load * 100.0);
        }
      }
    }
  }
}

// One sample of the seated passenger: each variant's pressure error per loaded sensor, and its
// region shares against the true ones.
void add_seated_sample(const mat::MatSpec& thesis, const sim::GroundTruth& truth,
                       const Pipelines& pipes, std::vector<VariantStats>& vs) {
  const double lo_n = kLoadPointsN.front(), hi_n = kLoadPointsN.back();
  for (std::size_t v = 0; v < pipes.size(); ++v) {
    const auto& map = pipes[v]->map();
    for (std::size_t i = 0; i < thesis.sensor_count(); ++i) {
      const double ft = truth.force_n[i];
      if (ft < 0.1) continue;
      if (!std::isfinite(map.pressure_kpa[i])) {
        ++vs[v].excluded;
        continue;
      }
      const double e =
          std::abs(map.pressure_kpa[i] - truth.pressure_kpa[i]) / truth.pressure_kpa[i] * 100.0;
      vs[v].seat_all.add(e);
      if (ft >= lo_n && ft <= hi_n) vs[v].seat_in.add(e);
    }
    const seat_agent::Metrics m =
        seat_agent::compute_metrics(thesis, pipes[v]->config().metrics, map);
    for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
      vs[v].region_pp.add(std::abs(m.region_share[r] - truth.region_share[r]) * 100.0);
    }
  }
}

// The passenger sits down; after settling, one sample a second for hold_s.
void measure_passenger(sim::SeatModel& seat, const mat::MatSpec& thesis,
                       const std::string& passenger, double hold_s, Pipelines& pipes,
                       std::vector<VariantStats>& vs) {
  for (auto& p : pipes) p->reset();
  seat.sit_down(sim::Passenger::preset(passenger), sim::Posture::kUpright);
  const int steps = static_cast<int>(std::lround((kSettleS + hold_s) / kFrameS));
  for (int k = 1; k <= steps; ++k) {
    seat.step(kFrameS, {});
    const sim::RawSample raw = seat.sample();
    const double t_ms = k * 40.0;
    for (auto& p : pipes) p->process_adc(raw.fsr_adc, t_ms);
    if (k * kFrameS < kSettleS - 1e-9 || k % 25 != 0) continue;
    add_seated_sample(thesis, seat.truth(), pipes, vs);
  }
}

// One seat of a unit: maintenance on its own sensors, the rig loads, then the passenger. Returns
// the maintenance records.
std::vector<seat_agent::MaintenanceRecord> run_seat(const Unit& unit, const mat::MatSpec& thesis,
                                                    const Population& pop,
                                                    const std::string& passenger,
                                                    double recline_deg, std::uint64_t seed,
                                                    std::vector<VariantStats>& vs) {
  sim::SeatConfig cfg;
  cfg.mat = unit.spec;
  cfg.passenger = std::nullopt;
  cfg.recline_deg = recline_deg;
  sim::SeatModel seat(cfg, seed);
  sim::CalibrationRig rig(unit.spec, seat.fsrs());
  const auto thesis_cal = seat_agent::CalibrationSet::from_mat(thesis);
  MaintenanceResult maintenance = run_maintenance(rig, thesis, thesis_cal);
  Pipelines pipes = make_pipelines(thesis, thesis_cal, maintenance);
  measure_rig_loads(rig, pop.rig_loads, thesis.sensor_count(), pipes, vs);
  rig.release();
  for (int k = 0; k < 25; ++k) rig.step(kFrameS);
  measure_passenger(seat, thesis, passenger, pop.hold_s, pipes, vs);
  return std::move(maintenance.records);
}

// Every seat of the population on one unit; the first seat's maintenance goes to maint_j.
std::vector<VariantStats> sweep_unit(const Unit& unit, const mat::MatSpec& thesis,
                                     const Population& pop, nlohmann::json& maint_j) {
  std::vector<VariantStats> vs(kVariants.size());
  for (const std::string& pname : pop.passengers) {
    for (double recline : pop.reclines) {
      for (int s = 0; s < pop.seeds; ++s) {
        const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(s);
        const auto records = run_seat(unit, thesis, pop, pname, recline, seed, vs);
        if (pname == pop.passengers.front() && recline == pop.reclines.front() && s == 0) {
          for (const auto& record : records) maint_j.push_back(maintenance_json(unit.name, record));
        }
      }
    }
  }
  return vs;
}

nlohmann::json unit_json(const Unit& unit, const std::vector<VariantStats>& vs) {
  nlohmann::json uj;
  uj["unit"] = unit.name;
  nlohmann::json vj = nlohmann::json::array();
  for (std::size_t v = 0; v < kVariants.size(); ++v) {
    vj.push_back({{"variant", kVariants[v].name},
                  {"calibration", kVariants[v].calibration},
                  {"creep_gate", kVariants[v].creep},
                  {"seat_error_in_range_percent", vs[v].seat_in.to_json()},
                  {"seat_error_all_active_percent", vs[v].seat_all.to_json()},
                  {"region_share_error_pp", vs[v].region_pp.to_json()},
                  {"rig_error_percent", vs[v].rig.to_json()},
                  {"excluded_samples", vs[v].excluded}});
  }
  uj["variants"] = vj;
  return uj;
}

void print_unit_table(const Unit& unit, const Population& pop,
                      const std::vector<VariantStats>& vs) {
  const double lo_n = kLoadPointsN.front(), hi_n = kLoadPointsN.back();
  std::printf("\n%s: %zu passengers x %zu reclines x %d seeds, %g s seated; rig %g/%g/%g N\n",
              unit.name.c_str(), pop.passengers.size(), pop.reclines.size(), pop.seeds, pop.hold_s,
              pop.rig_loads[0], pop.rig_loads[1], pop.rig_loads[2]);
  std::printf(
      "%-36s | seat %.2g..%.2g N: mean  p95   max | all active: mean   max | region pp: "
      "mean  max | rig: mean   max\n",
      "variant", lo_n, hi_n);
  for (std::size_t v = 0; v < kVariants.size(); ++v) {
    const auto& x = vs[v];
    std::printf(
        "%-36s |              %6.2f %5.2f %6.2f |           %6.2f %6.1f |         %5.2f "
        "%5.2f | %6.2f %6.2f\n",
        kVariants[v].name.c_str(), x.seat_in.mean(), x.seat_in.p95(), x.seat_in.max,
        x.seat_all.mean(), x.seat_all.max, x.region_pp.mean(), x.region_pp.max, x.rig.mean(),
        x.rig.max);
  }
}

void print_maintenance(const nlohmann::json& maint_j) {
  std::printf(
      "\nthesis: mean +-3.92 %%, max +-10.29 %%; target: mean <= 2 %%, max <= 6 %% in the "
      "calibrated range\n");
  std::printf("maintenance (first case of each unit):\n");
  for (const auto& m : maint_j) {
    std::printf("  %-16s %-5s %6.1f s  %s\n", m["kind"].get<std::string>().c_str(),
                m["passed"].get<bool>() ? "pass" : "FAIL", m["duration_s"].get<double>(),
                m["summary"].get<std::string>().c_str());
  }
}

int run_accuracy_bench(const Options& o) {
  const mat::MatSpec thesis = mat::MatSpec::thesis();
  const Population pop = population_of(o);
  const double lo_n = kLoadPointsN.front(), hi_n = kLoadPointsN.back();
  nlohmann::json out;
  out["calibrated_range_n"] = {lo_n, hi_n};
  out["calibrated_range_kpa"] = {lo_n / thesis.active_area_m2 / 1000.0,
                                 hi_n / thesis.active_area_m2 / 1000.0};
  out["thesis"] = {{"mean_error_percent", 3.92}, {"max_error_percent", 10.29}};
  out["target"] = {{"mean_error_percent", 2.0}, {"max_error_percent", 6.0}};
  nlohmann::json units_j = nlohmann::json::array();
  nlohmann::json maint_j = nlohmann::json::array();
  for (const Unit& unit : mat_units(thesis, o.unit_spread)) {
    const std::vector<VariantStats> vs = sweep_unit(unit, thesis, pop, maint_j);
    units_j.push_back(unit_json(unit, vs));
    if (!o.json) print_unit_table(unit, pop, vs);
  }
  out["units"] = units_j;
  out["maintenance"] = maint_j;
  out["population"] = {{"passengers", pop.passengers},
                       {"recline_deg", pop.reclines},
                       {"seeds", pop.seeds},
                       {"hold_s", pop.hold_s},
                       {"rig_loads_n", pop.rig_loads}};
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    print_maintenance(maint_j);
  }
  return 0;
}

}  // namespace

std::pair<CLI::App*, Run> add_accuracy_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("accuracy-bench",
                                 "pipeline pressure vs simulator truth, compensation off vs on");
  auto o = std::make_shared<Options>();
  cmd->add_flag("--json", o->json, "JSON instead of the table");
  cmd->add_flag("--quick", o->quick, "one seed, m50 only, 20 s hold");
  cmd->add_option("--seeds", o->seeds, "seeds per passenger and recline");
  cmd->add_option("--hold-s", o->hold_s, "seconds seated after settling (samples every 1 s)");
  cmd->add_option("--unit-spread", o->unit_spread,
                  "true-gain spread of the second mat unit (log-normal sigma)");
  return {cmd, [o]() { return run_accuracy_bench(*o); }};
}

}  // namespace lab
