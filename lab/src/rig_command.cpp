// seat-lab rig: record frames from the simulated calibration rig (thesis §4.2.2.2) at a known
// uniform load, in the recording format (docs/sensing.md). The known load is written into the
// header's source field as "load_n=F", which seat-lab calibrate reads.
//
//   seat-lab rig --load-n 1.57 --frames 50 --out rig-1.57.jsonl [--seed 7] [--unit-spread 0.15]
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "recording/recording.hpp"
#include "sim/rig.hpp"

namespace lab {

std::pair<CLI::App*, Run> add_rig_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("rig", "record the simulated calibration rig at a known load");
  struct Options {
    double load_n = 1.57;
    int frames = 50;
    std::string out;
    std::uint64_t seed = 7;
    double unit_spread = 0.0;
    std::uint64_t unit_seed = 11;
    double settle_s = 2.0;
    double period_ms = 40.0;
    bool ideal = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--load-n", o->load_n, "known force on every sensor, N")->required();
  cmd->add_option("--frames", o->frames, "frames to record after settling")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "recording to write (JSON Lines)")->required();
  cmd->add_option("--seed", o->seed, "sensor noise / linearity seed (same seed = same mat)");
  cmd->add_option("--unit-spread", o->unit_spread,
                  "log-normal spread of the true gains around Table A-0-1 (another mat unit)");
  cmd->add_option("--unit-seed", o->unit_seed, "seed of the unit's gains");
  cmd->add_option("--settle-s", o->settle_s, "seconds at the load before recording");
  cmd->add_option("--period-ms", o->period_ms, "frame period");
  cmd->add_flag("--ideal", o->ideal, "ideal sensors (no hysteresis, creep, noise, bow)");
  return {cmd, [o]() {
            const mat::MatSpec unit =
                sim::make_mat_unit(mat::MatSpec::thesis(), o->unit_spread, o->unit_seed);
            sim::FsrParams fsr;
            fsr.effects = !o->ideal;
            sim::CalibrationRig rig(unit, fsr, o->seed);
            rig.set_uniform_load(o->load_n);
            const double dt = o->period_ms / 1000.0;
            while (rig.time_s() < o->settle_s) rig.step(dt);
            char source[256];
            std::snprintf(source, sizeof source,
                          "sim-rig uniform load_n=%.17g seed=%llu unit_spread=%g unit_seed=%llu%s",
                          o->load_n, static_cast<unsigned long long>(o->seed), o->unit_spread,
                          static_cast<unsigned long long>(o->unit_seed), o->ideal ? " ideal" : "");
            seat_agent::RecordingWriter out(
                o->out, {.mat_name = unit.name, .calibration_id = "", .source = source});
            for (int k = 0; k < o->frames; ++k) {
              const auto& frame = rig.step(dt);
              out.write(frame, rig.time_ms());
            }
            out.flush();
            std::fprintf(stderr, "seat-lab rig: %d frames at %g N -> %s\n", o->frames, o->load_n,
                         o->out.c_str());
            return 0;
          }};
}

}  // namespace lab
