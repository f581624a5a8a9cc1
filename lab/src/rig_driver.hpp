// Runs a seat-agent maintenance procedure against the simulated rig (sim::CalibrationRig), in
// simulated time: each frame the rig applies what the procedure asks for.
//
//   sim::CalibrationRig rig(spec, {}, 7);
//   seat_agent::NormalizationProcedure proc(cal, {});
//   lab::run_on_rig(proc, rig);
#pragma once

#include "maintenance/maintenance.hpp"
#include "sim/rig.hpp"

namespace lab {

inline void apply_request(sim::CalibrationRig& rig, const seat_agent::RigRequest& request) {
  using Mode = seat_agent::RigRequest::Mode;
  switch (request.mode) {
    case Mode::kNone:
      rig.release();
      break;
    case Mode::kUniform:
      rig.set_uniform_load(request.load_n);
      break;
    case Mode::kSensor:
      rig.set_sensor_load(request.sensor_id, request.load_n);
      break;
  }
}

// 25 Hz frames (the thesis's control rate); at most max_s simulated seconds.
inline void run_on_rig(seat_agent::MaintenanceProcedure& procedure, sim::CalibrationRig& rig,
                       double dt_s = 0.04, double max_s = 3600.0) {
  const double end_s = rig.time_s() + max_s;
  while (!procedure.done() && rig.time_s() < end_s) {
    apply_request(rig, procedure.request());
    const auto& frame = rig.step(dt_s);
    procedure.feed(frame, rig.time_ms());
  }
}

}  // namespace lab
