// The sail's loads in array form (the mission check's fast path; sail.hpp's element-by-element
// ComputeLoads is the reference it is tested against, tests/engine/test_sail_arrays.cpp).
//
// SRP on one element (srp.hpp, Eq 2.4-2.10) rewritten without normalising anything per sun: with
// a = A n the element's area vector (m^2), d = a.u, c = min(|d| / |a|, 1) (cos of the incidence,
// about -n when lit from the back) and t |sin a| = u - c sgn(d) n,
//   F = -P [sgn(d) c (alpha c + beta) a + kappa c |a| u],
// alpha = Fn's c^2 coefficient minus kappa, beta = Fn's c coefficient, kappa = Ft's c sin a
// coefficient (0 for the ideal model or without Ft). So over all elements, with r the centroid
// and m = r x a (both fixed by the geometry, computed once per geometry):
//   F = -P [sum g a + (sum h) u],   T = -P [sum g m + (sum h r) x u],
//   g = sgn(d) c (alpha c + beta),  h = kappa c |a|,
// one pass over the arrays per sun direction (vectorised by the compiler).
// Symmetry: the sail's geometry is built for boom 0's side(s) only; a quadrant rotated by a
// multiple of 90 deg about z (exact in floating point) is evaluated as quadrant 0 under the sun
// rotated back, and its loads rotated forward.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/sail/sail.hpp"
#include "engine/sail/srp.hpp"

namespace cablessail::engine::sail {

// Elements as rows: area vector, moment of the area vector about the hub, centroid (sail frame).
class ElementArrays {
 public:
  void Clear() {
    rows_ = 0;
    mirror_y_ = false;
  }
  void Reserve(int rows);
  void Add(const SailElement& e);
  int size() const { return rows_; }
  double area_m2() const { return (mirror_y_ ? 2.0 : 1.0) * area_.head(rows_).sum(); }

  // Direct filling by a builder: Resize, write the area vector (columns 0-2) and the centroid
  // (6-8) of every row, then FinishRows (|a|, 1 / |a| and m = r x a, vectorised).
  void Resize(int rows);
  double* Column(int j) { return geometry_.col(j).data(); }
  void FinishRows();
  // From now on (until Clear or Resize) the rows stand for themselves and for their mirror
  // images under y -> -y with the front kept on the same side (area vector and centroid
  // mirrored): Loads adds the image's loads, F' = M F(M u), T' = -M T(M u), M = diag(1, -1, 1).
  void MirrorY() { mirror_y_ = true; }

  // The loads of all elements under the sun direction `sun` (unit).
  SailLoads Loads(const SrpModel& srp, const Eigen::Vector3d& sun) const;

  std::size_t Bytes() const;  // the memo's size estimate

 private:
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 9>;  // a (0-2), m = r x a (3-5), r (6-8)
  Rows geometry_;
  Eigen::ArrayXd area_, inv_area_;  // |a|, 1 / |a| (0 for a degenerate element)
  int rows_ = 0;
  bool mirror_y_ = false;

  SailLoads RowLoads(const SrpModel& srp, const Eigen::Vector3d& sun) const;  // the rows alone
};

// Vector rotated by quarter_turns x 90 deg about z (exact).
Eigen::Vector3d RotateQuarterTurns(const Eigen::Vector3d& v, int quarter_turns);
// The loads of a set of elements rotated by quarter_turns x 90 deg about z.
SailLoads RotateQuarterTurns(const SailLoads& loads, int quarter_turns);
// Sums the loads of two parts (force, torque, normal force, area).
void AddLoads(SailLoads& sum, const SailLoads& part);

// Boom 0 bent (its stations in the sail frame) with the quadrants on both its sides (0 and 3) cut
// into trapezoids as BentSailElements does: the same elements, quadrant 0's then quadrant 3's.
void BentBoomSidesInto(double boom_length_m, const BentBoom& boom0, ElementArrays& out);
// The sail with boom 0 bent (`sides` from BentBoomSidesInto) and, when `both`, boom 2 bent the
// same way (its sides are the 180 deg image of boom 0's); the other quadrants flat.
SailLoads BentPairLoads(double boom_length_m, const ElementArrays& sides, bool both,
                        const SrpModel& srp, const Eigen::Vector3d& sun);

// Quadrant 0's strips of the trapezoid roll sail (TrapezoidRollElements' first quarter).
void TrapezoidRollQuadrantInto(double boom_length_m, double spreader_length_m, double tip_twist_rad,
                               int elements, ElementArrays& out);
// All four quadrants from quadrant 0's strips (the roll sail is symmetric under 90 deg turns).
SailLoads FourQuadrantLoads(const ElementArrays& quadrant0, const SrpModel& srp,
                            const Eigen::Vector3d& sun);

}  // namespace cablessail::engine::sail
