#include "engine/sail/sail.hpp"

#include <cmath>
#include <numbers>

namespace cablessail::engine::sail {

using Eigen::Vector3d;

Vector3d BoomAxis(int boom) {
  switch (((boom % 4) + 4) % 4) {
    case 0:
      return {1, 0, 0};
    case 1:
      return {0, 1, 0};
    case 2:
      return {-1, 0, 0};
    default:
      return {0, -1, 0};
  }
}

Vector3d BoomNormal(int boom) { return BoomAxis(boom + 1); }

Vector3d SunDirection(double sia_rad, double clock_rad, int boom) {
  return std::sin(sia_rad) *
             (std::cos(clock_rad) * BoomAxis(boom) + std::sin(clock_rad) * BoomNormal(boom)) +
         std::cos(sia_rad) * Vector3d::UnitZ();
}

Vector3d BoomToSail(const Vector3d& p, int boom, double bend_sign) {
  return p.z() * BoomAxis(boom) + bend_sign * p.x() * Vector3d::UnitZ() -
         bend_sign * p.y() * BoomNormal(boom);
}

namespace {

// Quadrilateral A B C D (in order): vector area 1/2 (C - A) x (D - B) (exact for a planar quad,
// the mean normal of a skew one) at the area-weighted centroid of triangles ABC and ACD.
SailElement Quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  SailElement e;
  e.area_m2 = 0.5 * (c - a).cross(d - b);
  const double a1 = 0.5 * (b - a).cross(c - a).norm();
  const double a2 = 0.5 * (c - a).cross(d - a).norm();
  const double sum = a1 + a2;
  e.centroid_m = sum > 0.0 ? Vector3d((a1 * (a + b + c) + a2 * (a + c + d)) / (3.0 * sum))
                           : Vector3d((a + b + c + d) / 4.0);
  e.Finish();
  return e;
}

SailElement Triangle(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  SailElement e;
  e.centroid_m = (a + b + c) / 3.0;
  e.area_m2 = 0.5 * (b - a).cross(c - a);
  e.Finish();
  return e;
}

// Calls visit(element) for every element of the bent sail (quadrant by quadrant).
template <class Visit>
void ForEachBentElement(double L, const std::vector<const BentBoom*>& bent, Visit&& visit) {
  const BentBoom* by_index[4] = {nullptr, nullptr, nullptr, nullptr};
  for (const BentBoom* b : bent) by_index[((b->boom % 4) + 4) % 4] = b;
  for (int q = 0; q < 4; ++q) {
    const BentBoom* owner = by_index[q];
    double side = 1.0;  // +w of boom q points to boom q+1
    if (owner == nullptr && by_index[(q + 1) % 4] != nullptr) {
      owner = by_index[(q + 1) % 4];
      side = -1.0;  // -w of boom q+1 points to boom q
    }
    if (owner == nullptr) {
      visit(Triangle(Vector3d::Zero(), L * BoomAxis(q), L * BoomAxis(q + 1)));
      continue;
    }
    const auto& p = owner->stations_m;
    const int n = static_cast<int>(p.size()) - 1;
    const Vector3d w = side * BoomNormal(owner->boom);
    for (int i = 0; i < n; ++i) {
      const double w0 = L * (1.0 - static_cast<double>(i) / n);
      const double w1 = L * (1.0 - static_cast<double>(i + 1) / n);
      SailElement e = Quad(p[i], p[i + 1], p[i + 1] + w1 * w, p[i] + w0 * w);
      e.area_m2 *= side;  // front (+z when flat) on both sides of the boom
      e.normal *= side;
      visit(e);
    }
  }
}

// A long twisted strip between the attachment lines is a bilinear patch x(u, v) with u across
// the strip (a0 -> a1, b0 -> b1) and v along it (a -> b); its normal turns along v, so one mean
// normal at the centroid drops the correlation of tilt and lever arm (a bias that does not shrink
// with more strips). Each strip is therefore integrated by a Gauss-Legendre rule along v (exact
// for the vector area, whose integrand is linear in v) and the midpoint in u (exact for the area,
// second order in the strip width for the load): kStripGaussPoints elements per strip.
constexpr int kStripGaussPoints = 4;
constexpr double kGaussNode[kStripGaussPoints] = {0.0694318442029737, 0.3300094782075719,
                                                  0.6699905217924281, 0.9305681557970263};
constexpr double kGaussWeight[kStripGaussPoints] = {0.1739274225931373, 0.3260725774068627,
                                                    0.3260725774068627, 0.1739274225931373};

template <class Visit>
void VisitStrip(const Vector3d& a0, const Vector3d& a1, const Vector3d& b1, const Vector3d& b0,
                Visit&& visit) {
  const Vector3d am = 0.5 * (a0 + a1), bm = 0.5 * (b0 + b1);
  const Vector3d dv = bm - am;  // dx/dv at u = 1/2
  for (int g = 0; g < kStripGaussPoints; ++g) {
    const double v = kGaussNode[g];
    SailElement e;
    e.centroid_m = (1.0 - v) * am + v * bm;
    e.area_m2 = kGaussWeight[g] * ((1.0 - v) * (a1 - a0) + v * (b1 - b0)).cross(dv);
    e.Finish();
    visit(e);
  }
}

template <class Visit>
void ForEachTrapezoidRollElement(double L, double l, double phi_tip, int n, Visit&& visit) {
  const Vector3d z = Vector3d::UnitZ();
  for (int q = 0; q < 4; ++q) {
    const Vector3d eq = BoomAxis(q), en = BoomAxis(q + 1);
    auto a_at = [&](double s) {
      const double phi = phi_tip * s / L;
      return Vector3d(s * eq + l * (std::cos(phi) * en + std::sin(phi) * z));
    };
    auto b_at = [&](double s) {
      const double phi = phi_tip * s / L;
      return Vector3d(s * en + l * (std::cos(phi) * eq - std::sin(phi) * z));
    };
    Vector3d a0 = a_at(l), b0 = b_at(l);
    for (int i = 0; i < n; ++i) {
      const double s1 = l + (L - l) * (i + 1) / n;
      const Vector3d a1 = a_at(s1), b1 = b_at(s1);
      VisitStrip(a0, a1, b1, b0, visit);
      a0 = a1;
      b0 = b1;
    }
  }
}

void Accumulate(SailLoads& loads, const SailElement& e, const SrpModel& srp, const Vector3d& sun) {
  const Vector3d f = srp.Force(e.normal, e.area, sun);
  loads.force_n += f;
  loads.torque_nm += e.centroid_m.cross(f);
  loads.area_m2 += e.area;
}

}  // namespace

std::vector<SailElement> BentSailElements(double L, const std::vector<BentBoom>& bent) {
  std::vector<SailElement> out;
  std::vector<const BentBoom*> pointers;
  for (const auto& b : bent) pointers.push_back(&b);
  BentSailElementsInto(L, pointers, out);
  return out;
}

void BentSailElementsInto(double L, const std::vector<const BentBoom*>& bent,
                          std::vector<SailElement>& out) {
  out.clear();
  ForEachBentElement(L, bent, [&](const SailElement& e) { out.push_back(e); });
}

SailLoads BentSailLoads(double L, const std::vector<const BentBoom*>& bent, const SrpModel& srp,
                        const Vector3d& sun) {
  SailLoads loads;
  ForEachBentElement(L, bent, [&](const SailElement& e) { Accumulate(loads, e, srp, sun); });
  loads.normal_force_n = -loads.force_n.z();
  return loads;
}

std::vector<SailElement> SimplifiedRollElements(double L, double l, double phi) {
  std::vector<SailElement> out;
  const Vector3d z = Vector3d::UnitZ();
  for (int q = 0; q < 4; ++q) {
    const Vector3d eq = BoomAxis(q), en = BoomAxis(q + 1);
    const Vector3d a = L * eq + l * (std::cos(phi) * en + std::sin(phi) * z);
    const Vector3d b = L * en + l * (std::cos(phi) * eq - std::sin(phi) * z);
    out.push_back(Triangle(Vector3d::Zero(), a, b));
  }
  return out;
}

std::vector<SailElement> TrapezoidRollElements(double L, double l, double phi_tip, int n) {
  std::vector<SailElement> out;
  TrapezoidRollElementsInto(L, l, phi_tip, n, out);
  return out;
}

void TrapezoidRollElementsInto(double L, double l, double phi_tip, int n,
                               std::vector<SailElement>& out) {
  out.clear();
  out.reserve(4 * n * kStripGaussPoints);
  ForEachTrapezoidRollElement(L, l, phi_tip, n, [&](const SailElement& e) { out.push_back(e); });
}

SailLoads TrapezoidRollLoads(double L, double l, double phi_tip, int n, const SrpModel& srp,
                             const Vector3d& sun) {
  SailLoads loads;
  ForEachTrapezoidRollElement(L, l, phi_tip, n,
                              [&](const SailElement& e) { Accumulate(loads, e, srp, sun); });
  loads.normal_force_n = -loads.force_n.z();
  return loads;
}

SailLoads ComputeLoads(const std::vector<SailElement>& elements, const SrpModel& srp,
                       const Vector3d& sun) {
  SailLoads loads;
  for (const auto& e : elements) Accumulate(loads, e, srp, sun);
  loads.normal_force_n = -loads.force_n.z();
  return loads;
}

}  // namespace cablessail::engine::sail
