#include "sim/cabin.hpp"

#include <algorithm>
#include <cmath>

namespace sim {
namespace {
constexpr double kIsaScaleHeightM = 44330.8;
constexpr double kIsaExponent = 5.25588;
constexpr double kFeetToMetres = 0.3048;
}  // namespace

double isa_pressure_kpa(double altitude_m) {
  return kSeaLevelKpa * std::pow(1.0 - altitude_m / kIsaScaleHeightM, kIsaExponent);
}

double isa_altitude_m(double pressure_kpa) {
  return kIsaScaleHeightM * (1.0 - std::pow(pressure_kpa / kSeaLevelKpa, 1.0 / kIsaExponent));
}

CabinPressure::CabinPressure(double kpa) : constant_kpa_(kpa) {}

void CabinPressure::set_constant(double kpa, double /*now_s*/) {
  mode_ = Mode::kConstant;
  constant_kpa_ = kpa;
}

void CabinPressure::start_flight(const FlightProfile& profile, double now_s) {
  mode_ = Mode::kFlight;
  profile_ = profile;
  start_s_ = now_s;
}

void CabinPressure::rapid_decompression(double final_kpa, double tau_s, double now_s) {
  from_kpa_ = kpa_at(now_s);
  mode_ = Mode::kDecompression;
  final_kpa_ = final_kpa;
  tau_s_ = std::max(tau_s, 1e-3);
  start_s_ = now_s;
}

double CabinPressure::flight_duration_s(const FlightProfile& p) {
  const double climb_m = isa_altitude_m(p.cruise_kpa) - isa_altitude_m(p.ground_kpa);
  const double climb_s = climb_m / (p.climb_fpm * kFeetToMetres / 60.0);
  const double descent_s = climb_m / (p.descent_fpm * kFeetToMetres / 60.0);
  return p.ground_s + climb_s + p.cruise_s + descent_s;
}

double CabinPressure::kpa_at(double t_s) const {
  switch (mode_) {
    case Mode::kConstant:
      return constant_kpa_;
    case Mode::kDecompression:
      return final_kpa_ +
             (from_kpa_ - final_kpa_) * std::exp(-std::max(0.0, t_s - start_s_) / tau_s_);
    case Mode::kFlight:
      break;
  }
  const FlightProfile& p = profile_;
  const double ground_m = isa_altitude_m(p.ground_kpa);
  const double cruise_m = isa_altitude_m(p.cruise_kpa);
  const double climb_rate = p.climb_fpm * kFeetToMetres / 60.0;
  const double descent_rate = p.descent_fpm * kFeetToMetres / 60.0;
  const double climb_s = (cruise_m - ground_m) / climb_rate;
  const double descent_s = (cruise_m - ground_m) / descent_rate;
  double t = t_s - start_s_;
  double altitude = ground_m;
  if (t > p.ground_s) {
    t -= p.ground_s;
    if (t < climb_s) {
      altitude = ground_m + climb_rate * t;
    } else if (t < climb_s + p.cruise_s) {
      altitude = cruise_m;
    } else if (t < climb_s + p.cruise_s + descent_s) {
      altitude = cruise_m - descent_rate * (t - climb_s - p.cruise_s);
    }
  }
  return isa_pressure_kpa(altitude);
}

}  // namespace sim
