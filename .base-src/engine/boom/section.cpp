#include "engine/boom/section.hpp"

#include <cmath>
#include <numbers>

namespace cablessail::engine::boom {

namespace {
constexpr double kMm4 = 1e-12;  // mm^4 -> m^4
}  // namespace

FieldErrors Section::Validate() const {
  FieldErrors errors;
  auto positive = [&](double value, const char* path) {
    if (!std::isfinite(value) || value <= 0.0) errors.push_back({path, "must be > 0"});
  };
  positive(i_xx_m4, "/i_xx_m4");
  positive(i_yy_m4, "/i_yy_m4");
  positive(j_m4, "/j_m4");
  if (!std::isfinite(area_m2) || area_m2 < 0.0) errors.push_back({"/area_m2", "must be >= 0"});
  return errors;
}

Section NasaTracSection() {
  return {
      "nasa_trac",
      717.57738 * kMm4,
      491.53865 * kMm4,
      1209.11602 * kMm4,
      0.0,
      "NASA TRAC boom, Solidworks area moments at the centroid (thesis Table 2.5, after [23]). "
      "Lyy = 491.53865 mm^4 is taken as the stiffness against the bending a 0 deg tendon causes "
      "(only this value reproduces thesis Tables 2.7/2.8; see thesis-notes), Lxx = 717.57738 "
      "mm^4 the other axis; torsion constant J = Lzz = 1209.11602 mm^4, the polar moment as in "
      "the thesis (the St-Venant constant of the thin open section is far smaller). Area is "
      "not given by the thesis: 0 = unknown (set area_m2 to use gravity). The hollow-disk radii "
      "11.39486/5.04486 mm are geometry only."};
}

Section TapeTracSection() {
  return {
      "tape_trac",
      242.91932 * kMm4,
      157.15591 * kMm4,
      400.07523 * kMm4,
      2.0 * 25.40e-3 * 0.127e-3,
      "Tape-measure TRAC boom (two Stanley 1 in steel tapes), Solidworks area moments at the "
      "centroid (thesis Table 4.1). Lyy = 157.15591 mm^4 resists 0 deg tendon bending, the same "
      "Solidworks axis the thesis uses for the NASA TRAC (Table 2.5) and the value that "
      "reproduces thesis Table 4.7 (about 231 N -> 333 mm tip deflection on 2.5 m; Lxx would "
      "give about 215 mm); Lxx = 242.91932 mm^4 the other axis; J = Lzz = 400.07523 mm^4 (polar, "
      "as the thesis). Area = 2 flanges x 25.40 mm path x 0.127 mm thickness (Sec. 4.2.3)."};
}

Section CtmTubeSection() {
  Section s = HollowDiskSection(0.5 * 9.85e-3, 0.5 * 9.57e-3);
  s.name = "ctm_tube";
  s.source =
      "Collapsible Tubular Mast approximated as a hollow disk, inner diameter 9.57 mm, outer "
      "diameter 9.85 mm (thesis Appendix A). I = pi (Do^4 - Di^4) / 64, J = 2 I.";
  return s;
}

Section SolidRodSection(double diameter_m) {
  const double d2 = diameter_m * diameter_m;
  const double i = std::numbers::pi * d2 * d2 / 64.0;
  return {"solid_rod",
          i,
          i,
          2.0 * i,
          std::numbers::pi * d2 / 4.0,
          "Solid circular rod: I = pi d^4 / 64, J = pi d^4 / 32, A = pi d^2 / 4."};
}

Section HollowDiskSection(double outer_radius_m, double inner_radius_m) {
  const double ro2 = outer_radius_m * outer_radius_m;
  const double ri2 = inner_radius_m * inner_radius_m;
  const double i = std::numbers::pi * (ro2 * ro2 - ri2 * ri2) / 4.0;
  return {"hollow_disk",
          i,
          i,
          2.0 * i,
          std::numbers::pi * (ro2 - ri2),
          "Hollow circular disk: I = pi (ro^4 - ri^4) / 4, J = 2 I, A = pi (ro^2 - ri^2)."};
}

Section ExplicitSection(double i_xx_m4, double i_yy_m4, double j_m4, double area_m2) {
  return {"explicit", i_xx_m4, i_yy_m4, j_m4, area_m2, "Explicit values given by the user."};
}

}  // namespace cablessail::engine::boom
