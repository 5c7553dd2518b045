#include "engine/sail/sail.hpp"

#include <cmath>
#include <numbers>

#include "engine/sail/sail_detail.hpp"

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

using detail::Triangle;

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
    detail::ForEachBentQuadrantElement(L, *owner, side, visit);
  }
}

template <class Visit>
void ForEachTrapezoidRollElement(double L, double l, double phi_tip, int n, Visit&& visit) {
  for (int q = 0; q < 4; ++q)
    detail::ForEachTrapezoidRollQuadrantElement(L, l, phi_tip, n, q, visit);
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
  out.reserve(4 * n * detail::kStripGaussPoints);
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
