// The sail's loads in array form (see sail_arrays.hpp for the rewritten SRP sum).
#include "engine/sail/sail_arrays.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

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

void ElementArrays::Resize(int rows) {
  Reserve(rows);
  rows_ = rows;
  mirror_y_ = false;
}

void ElementArrays::FinishRows() {
  auto g = geometry_.topRows(rows_).array();
  auto area = area_.head(rows_), inv = inv_area_.head(rows_);
  area = (g.col(0).square() + g.col(1).square() + g.col(2).square()).sqrt();
  inv = (area > 0.0).select(area.inverse(), 0.0);
  g.col(3) = g.col(7) * g.col(2) - g.col(8) * g.col(1);  // m = r x a
  g.col(4) = g.col(8) * g.col(0) - g.col(6) * g.col(2);
  g.col(5) = g.col(6) * g.col(1) - g.col(7) * g.col(0);
}

std::size_t ElementArrays::Bytes() const {
  return sizeof(*this) + sizeof(double) * (geometry_.size() + 2 * area_.size());
}

SailLoads ElementArrays::Loads(const SrpModel& srp, const Vector3d& sun) const {
  SailLoads loads = RowLoads(srp, sun);
  if (!mirror_y_) return loads;
  const Vector3d m(1.0, -1.0, 1.0);
  const SailLoads image = RowLoads(srp, sun.cwiseProduct(m));
  loads.force_n += image.force_n.cwiseProduct(m);
  loads.torque_nm -= image.torque_nm.cwiseProduct(m);
  loads.normal_force_n += image.normal_force_n;
  loads.area_m2 += image.area_m2;
  return loads;
}

SailLoads ElementArrays::RowLoads(const SrpModel& srp, const Vector3d& sun) const {
  SailLoads loads;
  loads.area_m2 = area_.head(rows_).sum();
  const ArrayCoefficients k = CoefficientsOf(srp);
  const double* col[9];
  for (int j = 0; j < 9; ++j) col[j] = geometry_.col(j).data();
  // Two elements at a time in Eigen's fixed-size packets (SSE2 and up), ten running sums
  // (g a, g m, h r, h) per lane; a floating-point sum is never reassociated by the compiler.
  using Pair = Eigen::Array2d;
  auto pair = [](const double* p) { return Eigen::Map<const Pair, Eigen::Unaligned>(p); };
  Pair sum[10];
  for (auto& s : sum) s.setZero();
  int i = 0;
  for (; i + 2 <= rows_; i += 2) {
    const Pair d = pair(col[0] + i) * sun.x() + pair(col[1] + i) * sun.y() +
                   pair(col[2] + i) * sun.z();  // a.u
    // e = sgn(d) c: g = e (alpha |e| + beta) needs no branch on the sign.
    const Pair e = (d * pair(inv_area_.data() + i)).max(-1.0).min(1.0);
    const Pair g = e * (k.alpha * e.abs() + k.beta);
    const Pair h = k.kappa * e.abs() * pair(area_.data() + i);
    for (int j = 0; j < 6; ++j) sum[j] += g * pair(col[j] + i);
    for (int j = 6; j < 9; ++j) sum[j] += h * pair(col[j] + i);
    sum[9] += h;
  }
  double total[10];
  for (int j = 0; j < 10; ++j) total[j] = sum[j](0) + sum[j](1);
  for (; i < rows_; ++i) {  // an odd last element
    const double d = col[0][i] * sun.x() + col[1][i] * sun.y() + col[2][i] * sun.z();
    const double e = std::clamp(d * inv_area_(i), -1.0, 1.0);
    const double g = e * (k.alpha * std::abs(e) + k.beta);
    const double h = k.kappa * std::abs(e) * area_(i);
    for (int j = 0; j < 6; ++j) total[j] += g * col[j][i];
    for (int j = 6; j < 9; ++j) total[j] += h * col[j][i];
    total[9] += h;
  }
  const Vector3d ga(total[0], total[1], total[2]), gm(total[3], total[4], total[5]);
  const Vector3d hr(total[6], total[7], total[8]);
  const double p = srp.PressurePa();
  loads.force_n = -p * (ga + total[9] * sun);
  loads.torque_nm = -p * (gm + hr.cross(sun));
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
  // Quadrant 0 on boom 0's +w side, quadrant 3 on its -w side, w = (0, 1, 0) (as
  // ForEachBentElement). Trapezoid i: A = P_i, B = P_i+1, C = B + side w1 w, D = A + side w0 w,
  // w_k = L (1 - k / n) (sail_detail.hpp Quad, Sec. 2.5.1), the area vector turned by `side` so
  // the front is +z on both sides; rows (side 0: 0..n-1, side 1: n..2n-1).
  const auto& p = boom0.stations_m;
  const int n = static_cast<int>(p.size()) - 1;
  // A boom bent in its (e_0, z) plane (every station at y = 0, a direct tendon): side 1 is the
  // mirror image of side 0 under y -> -y (its rows would be side 0's with signs flipped, exactly):
  // only side 0 is stored, and Loads adds its image.
  const bool in_plane =
      std::all_of(p.begin(), p.end(), [](const Vector3d& v) { return v.y() == 0.0; });
  out.Resize(in_plane ? n : 2 * n);
  double* col[9];
  for (int j = 0; j < 9; ++j) col[j] = out.Column(j);
  for (int half = 0; half < (in_plane ? 1 : 2); ++half) {
    const double side = half == 0 ? 1.0 : -1.0;
    for (int i = 0; i < n; ++i) {
      const Vector3d& a = p[i];
      const Vector3d& b = p[i + 1];
      const double w0 = side * L * (1.0 - static_cast<double>(i) / n);
      const double w1 = side * L * (1.0 - static_cast<double>(i + 1) / n);
      const Vector3d c(b.x(), b.y() + w1, b.z()), d(a.x(), a.y() + w0, a.z());
      const Vector3d ca = c - a;
      const Vector3d area = 0.5 * side * ca.cross(d - b);
      const double a1 = 0.5 * (b - a).cross(ca).norm();
      const double a2 = 0.5 * ca.cross(d - a).norm();
      const double sum = a1 + a2;
      const Vector3d r = sum > 0.0 ? Vector3d((a1 * (a + b + c) + a2 * (a + c + d)) / (3.0 * sum))
                                   : Vector3d((a + b + c + d) / 4.0);
      const int row = half * n + i;
      for (int j = 0; j < 3; ++j) {
        col[j][row] = area(j);
        col[6 + j][row] = r(j);
      }
    }
  }
  out.FinishRows();
  if (in_plane) out.MirrorY();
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
  // Quadrant 0 (sail.hpp): attachment points a(s) = (s, l cos phi, l sin phi) by boom 0 and
  // b(s) = (l cos phi, s, -l sin phi) by boom 1, phi = phi_tip s / L, at stations s_k equally
  // spaced from l to L. The stations' phi are equally spaced too: cos and sin by the rotation
  // recurrence from the exact first step (error ~ k ulp, k <= n; the test bounds it).
  std::vector<double> s(n + 1), c(n + 1), sn(n + 1);
  for (int k = 0; k <= n; ++k) s[k] = k == 0 ? l : l + (L - l) * k / n;
  const double phi0 = phi_tip * l / L, dphi = phi_tip * (L - l) / (L * n);
  const double cd = std::cos(dphi), sd = std::sin(dphi);
  c[0] = std::cos(phi0);
  sn[0] = std::sin(phi0);
  for (int k = 1; k <= n; ++k) {
    c[k] = c[k - 1] * cd - sn[k - 1] * sd;
    sn[k] = sn[k - 1] * cd + c[k - 1] * sd;
  }
  // Strip i between stations i and i + 1, Gauss point g (sail_detail.hpp VisitStrip): with
  // X(v) = (1 - v) (a1 - a0) + v (b1 - b0) and dv = bm - am, area w_g X x dv at (1 - v) am + v bm.
  // Rows g n + i: each Gauss point's rows are contiguous (the loop vectorises).
  out.Resize(n * detail::kStripGaussPoints);
  double* col[9];
  for (int j = 0; j < 9; ++j) col[j] = out.Column(j);
  for (int g = 0; g < detail::kStripGaussPoints; ++g) {
    const double v = detail::kGaussNode[g], wg = detail::kGaussWeight[g];
    for (int i = 0; i < n; ++i) {
      const double ax0 = s[i], ay0 = l * c[i], az0 = l * sn[i];
      const double ax1 = s[i + 1], ay1 = l * c[i + 1], az1 = l * sn[i + 1];
      const double bx0 = ay0, by0 = ax0, bz0 = -az0, bx1 = ay1, by1 = ax1, bz1 = -az1;
      const double amx = 0.5 * (ax0 + ax1), amy = 0.5 * (ay0 + ay1), amz = 0.5 * (az0 + az1);
      const double bmx = 0.5 * (bx0 + bx1), bmy = 0.5 * (by0 + by1), bmz = 0.5 * (bz0 + bz1);
      const double dx = bmx - amx, dy = bmy - amy, dz = bmz - amz;
      const double xx = (1.0 - v) * (ax1 - ax0) + v * (bx1 - bx0);
      const double xy = (1.0 - v) * (ay1 - ay0) + v * (by1 - by0);
      const double xz = (1.0 - v) * (az1 - az0) + v * (bz1 - bz0);
      const int row = g * n + i;
      col[0][row] = wg * (xy * dz - xz * dy);
      col[1][row] = wg * (xz * dx - xx * dz);
      col[2][row] = wg * (xx * dy - xy * dx);
      col[6][row] = (1.0 - v) * amx + v * bmx;
      col[7][row] = (1.0 - v) * amy + v * bmy;
      col[8][row] = (1.0 - v) * amz + v * bmz;
    }
  }
  out.FinishRows();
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
