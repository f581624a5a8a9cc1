#include "sim/frame_source.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "firmware_bridge/electrical.hpp"

namespace sim {
namespace fb = firmware_bridge;
namespace {

// Stand-in pneumatics: the compressor raises an open air-spring toward its 6 kPa gauge limit at
// a rate proportional to volts (full volts: about 1 kPa/s); an open vent bleeds it with a 1 s time
// constant. Seconds, not milliseconds, as in the thesis's Fig. 6-6.
constexpr double kFillRateKpaPerSecondAtFullVolts = 1.0;
constexpr double kMaxGaugeKpa = 6.5;
constexpr double kVentTimeConstantS = 1.0;
constexpr double kBreathingPeriodS = 4.0;
constexpr double kBreathingDepth = 0.03;

}  // namespace

std::unique_ptr<PatternSource> PatternSource::fixed() {
  // Sensor ID k + 1 sits in mat half k / 36, section (k % 36) / 9, channel k % 9: a smooth bump
  // over the wiring order, 20 to 260 uS, inside every calibration curve's valid range.
  PatternRow row;
  for (std::size_t k = 0; k < fb::kFsrCount; ++k) {
    const double section = static_cast<double>((k % 36) / 9);
    const double channel = static_cast<double>(k % 9);
    const double along = std::exp(-std::pow((section - 1.5) / 1.2, 2.0));
    const double across = std::exp(-std::pow((channel - 4.0) / 3.0, 2.0));
    row.conductance_us[k] = 20.0 + 240.0 * along * across;
  }
  return std::make_unique<PatternSource>(std::vector<PatternRow>{row}, true);
}

std::unique_ptr<PatternSource> PatternSource::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open pattern file");
  std::vector<PatternRow> rows;
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    line = line.substr(0, line.find('#'));
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<double> values;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) {
      const std::string where =
          path + ":" + std::to_string(line_number) + ": field " + std::to_string(values.size() + 1);
      std::size_t used = 0;
      double value = 0;
      try {
        value = std::stod(field, &used);
      } catch (const std::exception&) {
        throw std::runtime_error(where + ": not a number: '" + field + "'");
      }
      if (field.find_first_not_of(" \t\r", used) != std::string::npos || !std::isfinite(value) ||
          value < 0) {
        throw std::runtime_error(where + ": expected a finite number >= 0, got '" + field + "'");
      }
      values.push_back(value);
    }
    if (values.size() < fb::kFsrCount || values.size() > fb::kFsrCount + 2) {
      throw std::runtime_error(path + ":" + std::to_string(line_number) + ": expected 72 to 74 " +
                               "numbers (conductances, [cabin kPa], [supply V]), got " +
                               std::to_string(values.size()));
    }
    PatternRow row;
    std::copy_n(values.begin(), fb::kFsrCount, row.conductance_us.begin());
    if (values.size() > fb::kFsrCount) row.cabin_kpa = values[fb::kFsrCount];
    if (values.size() > fb::kFsrCount + 1) row.supply_volts = values[fb::kFsrCount + 1];
    rows.push_back(row);
  }
  if (rows.empty()) throw std::runtime_error(path + ": no pattern rows");
  return std::make_unique<PatternSource>(std::move(rows), false);
}

PatternSource::PatternSource(std::vector<PatternRow> rows, bool breathing)
    : rows_(std::move(rows)), breathing_(breathing) {}

RawSample PatternSource::sample(std::uint32_t now_ms, const ActuatorState& actuators) {
  const double dt_s = started_ ? (now_ms - last_ms_) / 1000.0 : 0.0;
  started_ = true;
  last_ms_ = now_ms;

  const bool inlet_open = (actuators.valves & fb::kValveInlet) != 0;
  const std::array<std::uint8_t, 2> fill{fb::kValveFill1, fb::kValveFill2};
  const std::array<std::uint8_t, 2> vent{fb::kValveVent1, fb::kValveVent2};
  for (std::size_t i = 0; i < 2; ++i) {
    double& gauge = gauge_kpa_[i];
    if (inlet_open && (actuators.valves & fill[i]) != 0) {
      gauge += dt_s * kFillRateKpaPerSecondAtFullVolts * actuators.compressor_volts /
               fb::kMaxCompressorVolts;
    }
    if ((actuators.valves & vent[i]) != 0)
      gauge -= gauge * std::min(1.0, dt_s / kVentTimeConstantS);
    gauge = std::clamp(gauge, 0.0, kMaxGaugeKpa);
  }

  const PatternRow& row = rows_[next_row_];
  next_row_ = (next_row_ + 1) % rows_.size();
  const double scale =
      breathing_ ? 1.0 + kBreathingDepth *
                             std::sin(2.0 * std::numbers::pi * now_ms / 1000.0 / kBreathingPeriodS)
                 : 1.0;
  RawSample sample;
  for (std::size_t k = 0; k < fb::kFsrCount; ++k) {
    sample.fsr_adc[k] = fb::adc_from_conductance_us(row.conductance_us[k] * scale);
  }
  const double inlet_gauge =
      actuators.compressor_volts > 0 ? std::max(gauge_kpa_[0], gauge_kpa_[1]) : 0.0;
  sample.pressure_adc[0] = fb::adc_from_pressure_kpa(row.cabin_kpa);
  sample.pressure_adc[1] = fb::adc_from_pressure_kpa(row.cabin_kpa + gauge_kpa_[0]);
  sample.pressure_adc[2] = fb::adc_from_pressure_kpa(row.cabin_kpa + gauge_kpa_[1]);
  sample.pressure_adc[3] = fb::adc_from_pressure_kpa(row.cabin_kpa + inlet_gauge);
  sample.supply_adc = fb::adc_from_supply_volts(row.supply_volts);
  return sample;
}

}  // namespace sim
