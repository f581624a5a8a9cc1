// Maintenance procedures (maintenance/maintenance.hpp) against the simulated rig (sim/rig.hpp).
#include "maintenance/maintenance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mat/mat_spec.hpp"
#include "recording/files.hpp"
#include "recording/recording.hpp"
#include "sim/rig.hpp"

namespace {

using seat_agent::CalibrationSet;
using seat_agent::RigRequest;

void run(seat_agent::MaintenanceProcedure& p, sim::CalibrationRig& rig) {
  while (!p.done() && rig.time_s() < 3600) {
    const RigRequest r = p.request();
    if (r.mode == RigRequest::Mode::kUniform) {
      rig.set_uniform_load(r.load_n);
    } else if (r.mode == RigRequest::Mode::kSensor) {
      rig.set_sensor_load(r.sensor_id, r.load_n);
    } else {
      rig.release();
    }
    p.feed(rig.step(0.04), rig.time_ms());
  }
  ASSERT_TRUE(p.done());
}

sim::FsrParams ideal() {
  sim::FsrParams p;
  p.effects = false;
  return p;
}

TEST(Normalization, RecoversTrueGainsOfAnotherUnit) {
  const mat::MatSpec thesis = mat::MatSpec::thesis();
  const mat::MatSpec unit = sim::make_mat_unit(thesis, 0.2, 3);
  for (const bool effects : {false, true}) {
    sim::FsrParams fsr;
    fsr.effects = effects;
    sim::CalibrationRig rig(unit, fsr, 5);
    seat_agent::NormalizationProcedure proc(CalibrationSet::from_mat(thesis), {});
    run(proc, rig);
    const auto& rec = proc.record();
    ASSERT_TRUE(rec.passed) << rec.summary;
    ASSERT_EQ(rec.sensors.size(), 72u);
    const CalibrationSet& cal = proc.calibration();
    ASSERT_EQ(cal.load_point_count(), 3u);
    EXPECT_DOUBLE_EQ(cal.load_points_n[1], 1.57);
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < 72; ++i) {
      const double truth = unit.sensors[i].normalization_gain;
      const double err = std::abs(cal.gain(i, 1) / truth - 1.0) * 100.0;
      worst = std::max(worst, err);
      sum += err;
    }
    // Ideal sensors: ADC quantisation only. With the Table A-0-2 effects the per-sensor bow
    // (+-7 %) and the loading branch of the hysteresis (reads 4 % low) move the apparent gain: the
    // fitted gain absorbs them, as it should (a passenger loads the sensors the same way).
    EXPECT_LT(worst, effects ? 14.0 : 1.0) << "effects " << effects;
    EXPECT_LT(sum / 72, effects ? 6.0 : 0.5) << "effects " << effects;
    EXPECT_GT(rec.duration_ms(), 5000.0);
  }
}

TEST(Recalibration, FitsReferenceCurvesAndReassigns) {
  const mat::MatSpec thesis = mat::MatSpec::thesis();
  mat::MatSpec truth = thesis;
  const auto refs = seat_agent::RecalibrationProcedure::reference_sensors(thesis);
  // Known re-assignments on a synthetic mat: 12 non-reference sensors use another curve.
  int changed = 0;
  for (std::size_t i = 0; i < truth.sensors.size() && changed < 12; i += 5) {
    const int id = static_cast<int>(i) + 1;
    if (std::find(refs.begin(), refs.end(), id) != refs.end()) continue;
    truth.sensors[i].curve = (truth.sensors[i].curve + 3) % 7;
    ++changed;
  }
  sim::CalibrationRig rig(truth, ideal(), 9);
  seat_agent::RecalibrationProcedure proc(CalibrationSet::from_mat(thesis), refs, {});
  run(proc, rig);
  const auto& rec = proc.record();
  ASSERT_TRUE(rec.passed) << rec.summary;
  const CalibrationSet& cal = proc.calibration();
  // Fitted curve j = the reference sensor's true response: N_ref x Table 4-4 curve.
  for (std::size_t j = 0; j < 7; ++j) {
    const double n_ref = truth.sensor(refs[j]).normalization_gain;
    for (double g : {50.0, 150.0, 300.0}) {
      if (g > cal.curves[j].valid_max_conductance_us) continue;
      const double want = n_ref * thesis.curves[j].force_n(g);
      EXPECT_NEAR(cal.curves[j].force_n(g), want, 0.02 * want + 0.01)
          << "curve " << j << " G " << g;
    }
  }
  // Unchanged sensors keep their curve; changed ones get the true curve, or one of the same shape
  // (D < 1 %: Eq. 4-10 cannot tell them apart, and either serves with its gain).
  int exact = 0;
  for (std::size_t i = 0; i < 72; ++i) {
    const int want = truth.sensors[i].curve;
    const int got = cal.curve_of_sensor[i];
    if (want == thesis.sensors[i].curve) {
      EXPECT_EQ(got, want) << "unchanged sensor " << i + 1;
    } else if (got == want) {
      ++exact;
    } else {
      EXPECT_LT(rec.sensors[i].values[1], 1.0) << "sensor " << i + 1 << " got " << got;
    }
  }
  EXPECT_GE(exact, 9) << "of " << changed;
  EXPECT_NE(rec.summary.find("re-assigned"), std::string::npos);
  // Gains for the assigned curves: N_i / N_ref(curve) at every load point.
  for (std::size_t i = 0; i < 72; ++i) {
    const int c = truth.sensors[i].curve;
    if (cal.curve_of_sensor[i] != c) continue;
    const double want = truth.sensors[i].normalization_gain /
                        truth.sensor(refs[static_cast<std::size_t>(c)]).normalization_gain;
    EXPECT_NEAR(cal.gain(i, 0), want, 0.03 * want) << "sensor " << i + 1;
  }
}

TEST(ZeroCheck, FlagsALoadedSensor) {
  sim::CalibrationRig rig(mat::MatSpec::thesis(), {}, 2);
  seat_agent::ZeroCheckProcedure ok(72, {});
  run(ok, rig);
  EXPECT_TRUE(ok.record().passed) << ok.record().summary;

  seat_agent::ZeroCheckProcedure bad(72, {});
  rig.set_sensor_load(12, 1.0);  // something left on the seat: ignore the procedure's request
  while (!bad.done()) bad.feed(rig.step(0.04), rig.time_ms());
  const auto& rec = bad.record();
  EXPECT_FALSE(rec.passed);
  for (const auto& s : rec.sensors) EXPECT_EQ(s.passed, s.id != 12) << s.id;
  EXPECT_NE(rec.summary.find("12"), std::string::npos);
}

TEST(Preconditioning, PassesStableFailsDrifting) {
  sim::CalibrationRig stable(mat::MatSpec::thesis(), {}, 4);
  seat_agent::PreconditioningProcedure a(72, {});
  run(a, stable);
  EXPECT_TRUE(a.record().passed) << a.record().summary;

  sim::CalibrationRig drifting(mat::MatSpec::thesis(), {}, 4);
  drifting.fsrs().set_fault(20, sim::FsrFault::kDrifting, 1.0);  // +100 % per minute
  seat_agent::PreconditioningProcedure b(72, {});
  run(b, drifting);
  const auto& rec = b.record();
  EXPECT_FALSE(rec.passed);
  EXPECT_FALSE(rec.sensors[19].passed);
  EXPECT_FALSE(rec.sensors[19].note.empty());
  EXPECT_GT(rec.sensors[19].values.back(), 4.0);
  int failed = 0;
  for (const auto& s : rec.sensors) failed += s.passed ? 0 : 1;
  EXPECT_EQ(failed, 1);
}

TEST(MaintenanceRecord, CarriesPerSensorResultsAsJson) {
  sim::CalibrationRig rig(mat::MatSpec::thesis(), {}, 2);
  seat_agent::ZeroCheckProcedure zero(72, {});
  run(zero, rig);
  const auto j = nlohmann::json::parse(zero.record().to_json_text());
  EXPECT_EQ(j["kind"], "zero_check");
  EXPECT_EQ(j["sensors"].size(), 72u);
  EXPECT_TRUE(j["sensors"][0]["values"].contains("mean_us"));
  EXPECT_GT(j["duration_ms"].get<double>(), 2000.0);
  EXPECT_TRUE(j["inputs"].contains("threshold_us"));
  EXPECT_TRUE(j["passed"].get<bool>());
}

TEST(Calibrate, FitsFromRigRecordingsAndRoundTripsTheFile) {
  const mat::MatSpec thesis = mat::MatSpec::thesis();
  const mat::MatSpec unit = sim::make_mat_unit(thesis, 0.15, 8);
  const auto dir = std::filesystem::temp_directory_path() / "seat_maintenance_test";
  std::filesystem::create_directories(dir);
  std::vector<seat_agent::LoadedFrames> recs;
  for (double load : {0.5, 1.57, 5.0}) {
    sim::CalibrationRig rig(unit, ideal(), 3);
    rig.set_uniform_load(load);
    for (int k = 0; k < 50; ++k) rig.step(0.04);
    const std::string path = (dir / ("rig-" + std::to_string(load) + ".jsonl")).string();
    {
      seat_agent::RecordingWriter w(path, {.mat_name = unit.name,
                                           .calibration_id = "",
                                           .source = "sim-rig load_n=" + std::to_string(load)});
      for (int k = 0; k < 20; ++k) w.write(rig.step(0.04), rig.time_ms());
    }
    seat_agent::RecordingReader in(path);
    seat_agent::LoadedFrames lf;
    lf.load_n = load;
    seat_agent::RecordedFrame f;
    std::vector<double> g;
    while (in.next(f)) {
      seat_agent::frame_conductance_us(f.frame, 72, g);
      lf.conductance_us.push_back(g);
    }
    ASSERT_EQ(lf.conductance_us.size(), 20u);
    recs.push_back(std::move(lf));
  }
  seat_agent::MaintenanceRecord record;
  const CalibrationSet cal =
      seat_agent::fit_normalization(CalibrationSet::from_mat(thesis), recs, "rig test", &record);
  EXPECT_TRUE(record.passed) << record.summary;
  for (std::size_t i = 0; i < 72; ++i) {
    EXPECT_NEAR(cal.gain(i, 1), unit.sensors[i].normalization_gain,
                0.01 * unit.sensors[i].normalization_gain);
  }
  const std::string file = (dir / "cal.json").string();
  seat_agent::save_calibration_file(file, cal);
  const CalibrationSet back = seat_agent::load_calibration_file(file);
  EXPECT_EQ(back.id, "rig test");
  EXPECT_EQ(back.load_points_n, cal.load_points_n);
  EXPECT_EQ(back.curve_of_sensor, cal.curve_of_sensor);
  ASSERT_EQ(back.gains.size(), cal.gains.size());
  for (std::size_t k = 0; k < cal.gains.size(); ++k) EXPECT_DOUBLE_EQ(back.gains[k], cal.gains[k]);
  std::filesystem::remove_all(dir);
}

}  // namespace
