// Boom cross-section properties in the boom's body frame (d1, d2 = x1, x2 at the root, d3 along the
// backbone). SI units:
//   i_xx_m4: second moment of area about d1; resists curvature u1 (the bending a 90 deg tendon
//            causes), bending stiffness E*i_xx_m4.
//   i_yy_m4: second moment of area about d2; resists curvature u2 (the bending a 0 deg tendon
//            causes, tip toward +x1), bending stiffness E*i_yy_m4.
//   j_m4:    torsion constant, torsional stiffness G*j_m4.
//   area_m2: area (mass per length rho*A for gravity). 0 means "not known": gravity is refused.
#pragma once

#include <string>

#include "engine/common/status.hpp"

namespace cablessail::engine::boom {

struct Section {
  std::string name;
  double i_xx_m4 = 0.0;
  double i_yy_m4 = 0.0;
  double j_m4 = 0.0;
  double area_m2 = 0.0;
  std::string source;

  // Paths relative to the section ("/i_yy_m4": "must be > 0").
  FieldErrors Validate() const;
};

// NASA TRAC boom (thesis Table 2.5, Solidworks): Lyy = 491.53865 mm^4 resists 0 deg tendon bending
// (the only value that reproduces the thesis), Lxx = 717.57738 mm^4 the other axis, J = Lzz =
// 1209.11602 mm^4 (polar moment, as the thesis). Area not given by the thesis: 0 (unknown).
Section NasaTracSection();
// Tape-measure TRAC boom (thesis Table 4.1): Lyy = 157.15591 mm^4 resists 0 deg bending,
// Lxx = 242.91932 mm^4, J = Lzz = 400.07523 mm^4; area 2 * 25.40 mm * 0.127 mm (Sec. 4.2.3).
Section TapeTracSection();
// CTM boom as a thin tube (thesis Appendix A): inner diameter 9.57 mm, outer 9.85 mm.
Section CtmTubeSection();
// Solid circular rod of diameter d: I = pi d^4 / 64, J = pi d^4 / 32, A = pi d^2 / 4.
Section SolidRodSection(double diameter_m);
// Hollow circular disk (tube) with outer/inner radii: I = pi (ro^4 - ri^4) / 4, J = 2 I.
Section HollowDiskSection(double outer_radius_m, double inner_radius_m);
// Explicit values.
Section ExplicitSection(double i_xx_m4, double i_yy_m4, double j_m4, double area_m2);

}  // namespace cablessail::engine::boom
