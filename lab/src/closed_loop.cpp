#include "lab/closed_loop.hpp"

#include <cmath>

#include "firmware_bridge/electrical.hpp"

namespace lab {
namespace fb = firmware_bridge;

ClosedLoopSeat::ClosedLoopSeat(const ClosedLoopCase& c, std::uint64_t seed)
    : model_(
          [&] {
            sim::SeatConfig config;
            config.passenger = sim::Passenger::preset(c.passenger);
            config.posture = c.posture;
            config.recline_deg = c.recline_deg;
            if (c.pump_free_flow_l_per_min > 0) {
              config.pneumatics.compressor_free_flow_m3_per_s =
                  c.pump_free_flow_l_per_min / 1000.0 / 60.0;
            }
            return config;
          }(),
          seed),
      pipeline_(mat::MatSpec::thesis()),
      controller_(seat_agent::ControllerConfig{}),
      supervisor_(safety::SafetyConfig{}),
      period_s_(1.0 / c.rate_hz) {}

void ClosedLoopSeat::run_s(double seconds, const std::function<void(const LoopSample&)>& observe) {
  const int periods = static_cast<int>(std::lround(seconds / period_s_));
  for (int k = 0; k < periods; ++k) {
    const sim::ActuatorState actuators{.valves = command_.valves,
                                       .compressor_volts = command_.compressor_volts,
                                       .watchdog_tripped = false,
                                       .never_commanded = false};
    model_.step(period_s_, actuators);
    const sim::RawSample raw = model_.sample();
    const double t_ms = model_.time_s() * 1000.0;

    // The board's readings, as the agent converts them.
    const seat_agent::PressureMap& map = pipeline_.process_adc(raw.fsr_adc, t_ms);
    metrics_ = seat_agent::compute_metrics(pipeline_.spec(), pipeline_.config().metrics, map);
    seat_agent::PneumaticReading pneumatics;
    pneumatics.t_ms = t_ms;
    pneumatics.cabin_kpa = fb::pressure_kpa_from_adc(raw.pressure_adc[0]);
    for (std::size_t i = 0; i < 2; ++i) {
      pneumatics.gauge_kpa[i] =
          fb::pressure_kpa_from_adc(raw.pressure_adc[i + 1]) - pneumatics.cabin_kpa;
    }
    const safety::ActuatorCommand request = controller_.update(t_ms, &metrics_, pneumatics);

    safety::SafetyInputs in;
    in.now_ms = static_cast<std::int64_t>(t_ms);
    in.mat_frame_ms = in.now_ms;
    in.pneumatic_ms = in.now_ms;
    in.cabin_pressure_kpa = pneumatics.cabin_kpa;
    in.air_spring_gauge_kpa = pneumatics.gauge_kpa;
    in.supply_volts = fb::supply_volts_from_adc(raw.supply_adc);
    in.lockout = {.known = true, .active = false, .reason = safety::LockoutReason::kNone, .seq = 1};
    const safety::SafetyDecision& decision = supervisor_.update(in, request);
    command_ = decision.command;

    if (observe) {
      observe(
          {model_.time_s(), &model_.truth(), &metrics_, command_, decision.state, decision.faults});
    }
  }
}

}  // namespace lab
