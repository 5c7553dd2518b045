// Internal to engine/sail (sail.cpp, sail_arrays.cpp): the element builders both the
// element-by-element loads and the array form use, so the two see the same elements (sail.hpp
// describes the geometry; frames and units as there).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "engine/sail/sail.hpp"

namespace cablessail::engine::sail::detail {

// Quadrilateral A B C D (in order): vector area 1/2 (C - A) x (D - B) (exact for a planar quad,
// the mean normal of a skew one) at the area-weighted centroid of triangles ABC and ACD.
inline SailElement Quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  SailElement e;
  e.area_m2 = 0.5 * (c - a).cross(d - b);
  const double a1 = 0.5 * (b - a).cross(c - a).norm();
  const double a2 = 0.5 * (c - a).cross(d - a).norm();
  const double sum = a1 + a2;
  e.centroid_m = sum > 0.0 ? Eigen::Vector3d((a1 * (a + b + c) + a2 * (a + c + d)) / (3.0 * sum))
                           : Eigen::Vector3d((a + b + c + d) / 4.0);
  e.Finish();
  return e;
}

inline SailElement Triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c) {
  SailElement e;
  e.centroid_m = (a + b + c) / 3.0;
  e.area_m2 = 0.5 * (b - a).cross(c - a);
  e.Finish();
  return e;
}

// The trapezoids of one quadrant next to the bent boom `owner` (Sec. 2.5.1): between stations
// P_i, P_i+1, parallel sides along side * w (w = the owner's in-plane normal) of length L - s_i.
template <class Visit>
void ForEachBentQuadrantElement(double L, const BentBoom& owner, double side, Visit&& visit) {
  const auto& p = owner.stations_m;
  const int n = static_cast<int>(p.size()) - 1;
  const Eigen::Vector3d w = side * BoomNormal(owner.boom);
  for (int i = 0; i < n; ++i) {
    const double w0 = L * (1.0 - static_cast<double>(i) / n);
    const double w1 = L * (1.0 - static_cast<double>(i + 1) / n);
    SailElement e = Quad(p[i], p[i + 1], p[i + 1] + w1 * w, p[i] + w0 * w);
    e.area_m2 *= side;  // front (+z when flat) on both sides of the boom
    e.normal *= side;
    visit(e);
  }
}

// A long twisted strip between the attachment lines is a bilinear patch x(u, v) with u across
// the strip (a0 -> a1, b0 -> b1) and v along it (a -> b); its normal turns along v, so one mean
// normal at the centroid drops the correlation of tilt and lever arm (a bias that does not shrink
// with more strips). Each strip is therefore integrated by a Gauss-Legendre rule along v (exact
// for the vector area, whose integrand is linear in v) and the midpoint in u (exact for the area,
// second order in the strip width for the load): kStripGaussPoints elements per strip.
inline constexpr int kStripGaussPoints = 4;
inline constexpr double kGaussNode[kStripGaussPoints] = {0.0694318442029737, 0.3300094782075719,
                                                         0.6699905217924281, 0.9305681557970263};
inline constexpr double kGaussWeight[kStripGaussPoints] = {0.1739274225931373, 0.3260725774068627,
                                                           0.3260725774068627, 0.1739274225931373};

template <class Visit>
void VisitStrip(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                const Eigen::Vector3d& b0, Visit&& visit) {
  const Eigen::Vector3d am = 0.5 * (a0 + a1), bm = 0.5 * (b0 + b1);
  const Eigen::Vector3d dv = bm - am;  // dx/dv at u = 1/2
  for (int g = 0; g < kStripGaussPoints; ++g) {
    const double v = kGaussNode[g];
    SailElement e;
    e.centroid_m = (1.0 - v) * am + v * bm;
    e.area_m2 = kGaussWeight[g] * ((1.0 - v) * (a1 - a0) + v * (b1 - b0)).cross(dv);
    e.Finish();
    visit(e);
  }
}

// Quadrant q's strips of the trapezoid roll sail: attachment lines at the spreader length l from
// booms q and q+1, twist phi(s) = phi_tip s / L, strips at equal s from l to L.
template <class Visit>
void ForEachTrapezoidRollQuadrantElement(double L, double l, double phi_tip, int n, int q,
                                         Visit&& visit) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d eq = BoomAxis(q), en = BoomAxis(q + 1);
  // Both attachment points at station s share the twist's sine and cosine.
  auto at = [&](double s, Eigen::Vector3d& a, Eigen::Vector3d& b) {
    const double phi = phi_tip * s / L;
    const double c = std::cos(phi), sn = std::sin(phi);
    a = s * eq + l * (c * en + sn * z);
    b = s * en + l * (c * eq - sn * z);
  };
  Eigen::Vector3d a0, b0, a1, b1;
  at(l, a0, b0);
  for (int i = 0; i < n; ++i) {
    const double s1 = l + (L - l) * (i + 1) / n;
    at(s1, a1, b1);
    VisitStrip(a0, a1, b1, b0, visit);
    a0 = a1;
    b0 = b1;
  }
}

}  // namespace cablessail::engine::sail::detail
