// Cabin pressure over a flight: ground, a climb at a normal cabin rate (ISA pressure-altitude),
// cruise at about 77.9 kPa (thesis §3), descent and ground again; and a rapid decompression that
// falls exponentially toward the outside pressure. Pure: a function of simulated time.
//
//   sim::CabinPressure cabin(101.325);
//   cabin.start_flight({.cruise_kpa = 77.9, .cruise_s = 600}, /*now_s=*/0);
//   double p = cabin.kpa_at(900.0);
//   cabin.rapid_decompression(/*final_kpa=*/18.8, /*tau_s=*/3.0, /*now_s=*/1200.0);
#pragma once

namespace sim {

inline constexpr double kSeaLevelKpa = 101.325;

// ISA troposphere: pressure at a pressure-altitude and back.
double isa_pressure_kpa(double altitude_m);
double isa_altitude_m(double pressure_kpa);

struct FlightProfile {
  double ground_s = 60;      // on the ground before the climb
  double cruise_kpa = 77.9;  // cabin at cruise (~7,100 ft cabin altitude)
  double climb_fpm = 500;    // cabin climb rate, feet per minute
  double cruise_s = 1800;
  double descent_fpm = 300;  // cabin descent rate
  double ground_kpa = kSeaLevelKpa;
};

class CabinPressure {
 public:
  explicit CabinPressure(double kpa = kSeaLevelKpa);
  void set_constant(double kpa, double now_s);
  void start_flight(const FlightProfile& profile, double now_s);
  // From whatever the cabin reads at now_s toward final_kpa with time constant tau_s.
  void rapid_decompression(double final_kpa, double tau_s, double now_s);
  double kpa_at(double t_s) const;
  // Seconds from the flight's start to the end of its descent.
  static double flight_duration_s(const FlightProfile& profile);

 private:
  enum class Mode { kConstant, kFlight, kDecompression };
  Mode mode_ = Mode::kConstant;
  double constant_kpa_ = kSeaLevelKpa;
  double start_s_ = 0;
  FlightProfile profile_;
  double from_kpa_ = 0, final_kpa_ = 0, tau_s_ = 1;
};

}  // namespace sim
