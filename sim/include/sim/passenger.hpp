// The passenger as the seat sees them: anthropometry from sex and percentile (thesis Tables 3-3,
// 3-4, A-0-5; female values and statures from outside the thesis, docs/simulator.md), the back's
// contour (sacrum, lumbar hollow, thoracic kyphosis), the posture, and the thesis link model that
// turns body weight and backrest recline into the normal load on the backrest (§3.1.2, no shear
// on the backrest) and its moment about the hip.
//
//   sim::Passenger p = sim::Passenger::preset("m50");               // throws on unknown names
//   sim::Passenger q = sim::Passenger::make(sim::Sex::kFemale, 5.0);
//   sim::BackrestLoad load = sim::backrest_load(p, /*recline_deg=*/100.0);
//   load.normal_n;   load.moment_about_hip_nm;   load.pan_angle_deg;  // Eq. 3-36
//   double z = p.back_protrusion_m(/*across_m=*/0.02, /*above_seat_m=*/0.3);
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sim {

enum class Sex { kFemale, kMale };
enum class Posture { kUpright, kSlouched };

std::string_view to_string(Posture posture);

inline constexpr double kGravityMps2 = 9.80665;

struct Passenger {
  std::string name;  // "m50", "f05", ... or "custom"
  Sex sex = Sex::kMale;
  double percentile = 50;
  double mass_kg = 0;
  double stature_m = 0;
  // Body weight shares (thesis Table 3-4 / A-0-6): upper back (head, neck, thorax, upper arms),
  // lumbar (abdomen, pelvis, forearms, hands), thigh, leg. Sum to 1.
  double share_upper_back = 0, share_lumbar = 0, share_thigh = 0, share_leg = 0;
  // Link lengths (thesis Table 3-3, scaled by stature) and centre-of-gravity fractions from the
  // lower joint. The lumbar link runs from the hip joint to the thoraco-lumbar joint.
  double lumbar_link_m = 0, upper_back_link_m = 0;
  double lumbar_cg_fraction = 0.434, upper_back_cg_fraction = 0.398;
  double hip_height_m = 0;  // hip joint above the compressed seat surface
  // Back contour (see back_protrusion_m): these vary between people.
  double lumbar_depth_m = 0;     // depth of the lumbar hollow behind the sacrum-scapula line
  double lumbar_height_m = 0;    // height of the hollow's deepest point above the seat
  double kyphosis_height_m = 0;  // apex of the thoracic curve above the seat
  double back_half_width_m = 0;  // half the back's width that can touch the backrest
  double cross_radius_m = 0;     // radius of the back's convexity across
  double spine_groove_m = 0;     // depth of the groove along the spine between the muscles

  static Passenger make(Sex sex, double percentile);
  // "f05", "f50", "f95", "m05", "m50", "m95", or any "f"/"m" followed by a percentile 1..99.
  static Passenger preset(std::string_view name);

  double weight_n() const { return mass_kg * kGravityMps2; }
  // How far the skin stands out toward the backrest, in metres, at a point `across_m` from the
  // spine and `above_seat_m` above the seat, relative to the line through the sacrum and the
  // shoulder blades with the trunk parallel to the backrest; negative = recessed. -1 off the back.
  double back_protrusion_m(double across_m, double above_seat_m, Posture posture) const;
};

struct BackrestLoad {
  double normal_n = 0;             // normal load the backrest must carry (zero shear)
  double moment_about_hip_nm = 0;  // its moment about the hip joint
  double centre_of_pressure_above_seat_m = 0;
  double trunk_angle_deg = 0;   // trunk from vertical, backrest recline plus the posture's lean
  double pelvis_angle_deg = 0;  // Eq. 3-35: gamma = 17/18 delta, from upright
  double pan_angle_deg = 0;     // Eq. 3-36: beta = -0.61 delta + 57.1 deg
};

// Backrest recline delta in degrees (90 = upright; the model covers 90..125). Extra lean of the
// trunk for the posture: upright 4 deg, slouched 12 deg (invented, docs/simulator.md).
BackrestLoad backrest_load(const Passenger& passenger, double recline_deg,
                           Posture posture = Posture::kUpright);

double posture_lean_deg(Posture posture);

}  // namespace sim
