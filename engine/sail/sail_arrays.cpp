// The sail's loads in array form (see sail_arrays.hpp for the rewritten SRP sum).
#include "engine/sail/sail_arrays.hpp"

#include <algorithm>

#include "engine/sail/sail_detail.hpp"

namespace cablessail::engine::sail {

using Eigen::Vector3d;

namespace {

// The coefficients of F / P in sail_arrays.hpp's form, from the model's Eq 2.4 / 2.7-2.8 /
// 2.9-2.10 (Fn / (P A) = c2 c^2 + c1 c, Ft / (P A) = kappa c sin a).
struct ArrayCoefficients {
  double alpha = 0.0, beta = 0.0, kappa = 0.0;
};

ArrayCoefficients CoefficientsOf(const SrpModel& m) {
  ArrayCoefficients k;
  double c2 = 0.0, c1 = 0.0;
  switch (m.kind) {
    case SrpModelKind::kIdeal:
      c2 = m.eta;
      break;
    case SrpModelKind::kSpecularDiffuse:
      c2 = 1.0 + m.rho_specular;
      c1 = 2.0 / 3.0 * m.rho_diffuse;
      k.kappa = 1.0 - m.rho_specular;
      break;
    case SrpModelKind::kOptical: {
      const Film& f = m.film;
      c2 = 1.0 + f.r * f.s;
      c1 = f.bf * f.r * (1.0 - f.s) + (1.0 - f.r) * (f.ef * f.bf - f.eb * f.bb) / (f.ef + f.eb);
      k.kappa = 1.0 - f.r * f.s;
      break;
    }
  }
  if (!m.include_transverse_force) k.kappa = 0.0;
  k.alpha = c2 - k.kappa;
  k.beta = c1;
  return k;
}

}  // namespace

void ElementArrays::Reserve(int rows) {
  if (geometry_.rows() >= rows) return;
  geometry_.conservativeResize(rows, Eigen::NoChange);
  area_.conservativeResize(rows);
  inv_area_.conservativeResize(rows);
}

void ElementArrays::Add(const SailElement& e) {
  if (rows_ == geometry_.rows()) Reserve(std::max(16, 2 * rows_));
  const Vector3d m = e.centroid_m.cross(e.area_m2);
  geometry_.row(rows_) << e.area_m2.transpose(), m.transpose(), e.centroid_m.transpose();
  area_(rows_) = e.area;
  inv_area_(rows_) = e.area > 0.0 ? 1.0 / e.area : 0.0;
  ++rows_;
}

std::size_t ElementArrays::Bytes() const {
  return sizeof(*this) + sizeof(double) * (geometry_.size() + 2 * area_.size());
}

SailLoads ElementArrays::Loads(const SrpModel& srp, const Vector3d& sun) const {
  SailLoads loads;
  loads.area_m2 = area_m2();
  if (rows_ == 0) return loads;
  const ArrayCoefficients k = CoefficientsOf(srp);
  const auto rows = geometry_.topRows(rows_);
  thread_local Eigen::ArrayXd g_, h_;  // scratch: no allocation once grown
  g_.resize(rows_);
  h_.resize(rows_);
  // d = a.u, c = min(|d| / |a|, 1), g = sgn(d) c (alpha c + beta), h = kappa c |a|.
  g_ = (rows.leftCols<3>() * sun).array();           // d
  h_ = (g_.abs() * inv_area_.head(rows_)).min(1.0);  // c
  g_ = g_.sign() * h_ * (k.alpha * h_ + k.beta);
  h_ *= k.kappa * area_.head(rows_);
  const Eigen::Matrix<double, 6, 1> ga_gm = rows.leftCols<6>().transpose() * g_.matrix();
  const Vector3d hr = rows.rightCols<3>().transpose() * h_.matrix();
  const double p = srp.PressurePa();
  loads.force_n = -p * (ga_gm.head<3>() + h_.sum() * sun);
  loads.torque_nm = -p * (ga_gm.tail<3>() + hr.cross(sun));
  loads.normal_force_n = -loads.force_n.z();
  return loads;
}

Vector3d RotateQuarterTurns(const Vector3d& v, int quarter_turns) {
  switch (((quarter_turns % 4) + 4) % 4) {
    case 0:
      return v;
    case 1:
      return {-v.y(), v.x(), v.z()};
    case 2:
      return {-v.x(), -v.y(), v.z()};
    default:
      return {v.y(), -v.x(), v.z()};
  }
}

SailLoads RotateQuarterTurns(const SailLoads& loads, int quarter_turns) {
  SailLoads out = loads;
  out.force_n = RotateQuarterTurns(loads.force_n, quarter_turns);
  out.torque_nm = RotateQuarterTurns(loads.torque_nm, quarter_turns);
  return out;
}

void AddLoads(SailLoads& sum, const SailLoads& part) {
  sum.force_n += part.force_n;
  sum.torque_nm += part.torque_nm;
  sum.normal_force_n += part.normal_force_n;
  sum.area_m2 += part.area_m2;
}

void BentBoomSidesInto(double L, const BentBoom& boom0, ElementArrays& out) {
  out.Clear();
  out.Reserve(2 * (static_cast<int>(boom0.stations_m.size()) - 1));
  // Quadrant 0 lies on boom 0's +w side, quadrant 3 on its -w side (as ForEachBentElement).
  for (double side : {1.0, -1.0})
    detail::ForEachBentQuadrantElement(L, boom0, side, [&](const SailElement& e) { out.Add(e); });
}

SailLoads BentPairLoads(double L, const ElementArrays& sides, bool both, const SrpModel& srp,
                        const Vector3d& sun) {
  SailLoads loads = sides.Loads(srp, sun);
  if (both) {
    // Boom 2's sides (quadrants 2 and 1) are boom 0's turned by 180 deg.
    AddLoads(loads, RotateQuarterTurns(sides.Loads(srp, RotateQuarterTurns(sun, 2)), 2));
  } else {
    for (int q : {1, 2}) {  // flat triangles (hub, tip q, tip q+1)
      const SailElement e =
          detail::Triangle(Vector3d::Zero(), L * BoomAxis(q), L * BoomAxis(q + 1));
      const Vector3d f = srp.Force(e.normal, e.area, sun);
      loads.force_n += f;
      loads.torque_nm += e.centroid_m.cross(f);
      loads.normal_force_n -= f.z();
      loads.area_m2 += e.area;
    }
  }
  return loads;
}

void TrapezoidRollQuadrantInto(double L, double l, double phi_tip, int n, ElementArrays& out) {
  out.Clear();
  out.Reserve(n * detail::kStripGaussPoints);
  detail::ForEachTrapezoidRollQuadrantElement(L, l, phi_tip, n, 0,
                                              [&](const SailElement& e) { out.Add(e); });
}

SailLoads FourQuadrantLoads(const ElementArrays& quadrant0, const SrpModel& srp,
                            const Vector3d& sun) {
  SailLoads loads;
  // Quadrant q is quadrant 0 turned by q x 90 deg: its loads are quadrant 0's under the sun turned
  // back, turned forward.
  for (int q = 0; q < 4; ++q)
    AddLoads(loads, RotateQuarterTurns(quadrant0.Loads(srp, RotateQuarterTurns(sun, -q)), q));
  return loads;
}

}  // namespace cablessail::engine::sail
