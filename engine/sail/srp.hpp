// Solar radiation pressure (SRP) force on a flat sail element (thesis ch. 2, Eq 2.4-2.10).
//
// Frame-free: the element has a unit front normal n (the side that faces the sun when flat) and
// area A (m^2); u is the unit vector from the sail toward the sun; cos a = n.u (a = incidence,
// the thesis' SIA for the whole flat sail). P = 4.563e-6 N/m^2 at 1 AU, scaled by 1/d^2 (d in AU).
// The force on the element is F = -Fn n - Ft t with t = (u - cos a n)/sin a the in-plane direction
// toward the sun (photons push along -u, so Ft acts along -t):
//   ideal            Fn = eta P A cos^2 a, Ft = 0                                      (Eq 2.4)
//   specular_diffuse Fn = P A [(1 + rho_s) cos^2 a + 2/3 rho_d cos a]                  (Eq 2.7)
//                    Ft = P A (1 - rho_s) cos a sin a                                  (Eq 2.8)
//   optical          Fn = P A [(1 + r s) cos^2 a + Bf r (1 - s) cos a
//                          + (1 - r)(ef Bf - eb Bb)/(ef + eb) cos a]                  (Eq 2.9)
//                    Ft = P A (1 - r s) cos a sin a                                    (Eq 2.10)
// (the McInnes / Wie non-ideal flat plate; the thesis' Eq 2.9-2.10 are garbled in the text).
// `include_transverse_force = false` drops Ft (the thesis' torque numbers look as if it did).
// An element lit from the back (cos a < 0) is treated with the same coefficients about -n
// (an approximation: the back film properties are not modelled); cos a = 0 gives no force.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::engine::sail {

inline constexpr double kSolarPressureAt1AuPa = 4.563e-6;  // N/m^2 (thesis Sec. 2.4)
// The sun distances P = P0 / d^2 holds for here: the point-source law needs the sail well outside
// the Sun (radius 0.00465 AU; 0.01 AU is about two radii), 100 AU is past the heliopause.
inline constexpr double kMinDistanceAu = 0.01;
inline constexpr double kMaxDistanceAu = 100.0;

// Optical properties of a sail film (McInnes notation).
struct Film {
  std::string name;
  double r = 0.0;   // front reflectivity
  double s = 0.0;   // specular fraction of the reflection
  double bf = 0.0;  // front non-Lambertian coefficient
  double bb = 0.0;  // back non-Lambertian coefficient
  double ef = 0.0;  // front emissivity
  double eb = 0.0;  // back emissivity
  std::string source;

  FieldErrors Validate() const;  // paths "/r", "/s", ...
};

// nea_scout_cp1: NEA Scout 2.5 um CP1 polyimide, 100 nm Al front (thesis Table 2.6).
const std::vector<Film>& FilmPresets();
const Film* FindFilm(std::string_view name);

// The specular/diffuse model's reflectances (Eq 2.7-2.8) taken from a film: of the fraction r it
// reflects, the fraction s specularly (McInnes' notation, as Eq 2.9), so rho_s = r s and
// rho_d = r (1 - s); the mission check's defaults for rho_specular and rho_diffuse.
struct Reflectances {
  double specular = 0.0, diffuse = 0.0;
};
Reflectances SpecularDiffuseFromFilm(double r, double s);

enum class SrpModelKind { kIdeal, kSpecularDiffuse, kOptical };
std::string_view SrpModelName(SrpModelKind kind);  // "ideal", "specular_diffuse", "optical"

struct SrpModel {
  SrpModelKind kind = SrpModelKind::kOptical;
  double eta = 1.8;           // ideal: overall thrust coefficient (Eq 2.4)
  double rho_specular = 0.0;  // specular_diffuse: fraction specularly reflected
  double rho_diffuse = 0.0;   // specular_diffuse: fraction diffusely reflected
  Film film;                  // optical
  double distance_au = 1.0;   // sun distance
  bool include_transverse_force = true;

  double PressurePa() const { return kSolarPressureAt1AuPa / (distance_au * distance_au); }
  // Fn / (P A) and Ft / (P A) at cos a in [0, 1].
  double NormalCoefficient(double cos_a) const;
  double TransverseCoefficient(double cos_a) const;
  // Force (N) on a flat element; `area_vector` = A n (m^2), `sun` unit.
  Eigen::Vector3d Force(const Eigen::Vector3d& area_vector, const Eigen::Vector3d& sun) const;
  // The same with the unit normal and the area given separately (no normalisation).
  Eigen::Vector3d Force(const Eigen::Vector3d& unit_normal, double area_m2,
                        const Eigen::Vector3d& sun) const;

  FieldErrors Validate() const;  // paths "/eta", "/film/r", "/distance_au", ...
};

}  // namespace cablessail::engine::sail
