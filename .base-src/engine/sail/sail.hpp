// Square solar sail on four diagonal booms, cut into flat elements that follow the deformed booms
// (thesis ch. 2, Sec. 2.4-2.5).
//
// Sail frame (SI, m): hub and sail centre at the origin, flat sail in the x-y plane, front (sunlit
// at 0 deg SIA) normal +z. Boom j = 0..3 runs from the hub along e_j = (cos j 90deg, sin j 90deg,
// 0) to a sail corner at distance L (the boom length = half the sail diagonal, so the sail area is
// 2 L^2; Eq 2.3 L = sqrt(A / 2)). w_j = z x e_j = e_{j+1} is the in-plane normal of boom j.
// Quadrant q is the right triangle (hub, tip q, tip q+1).
//
// Pitch/yaw (lateral bending): a quadrant next to a bent boom is cut into `elements` trapezoids
// perpendicular to that boom: between stations s_i = i L / N (arc length, interpolated from the
// backbone samples whatever their spacing, engine/sail/mission.cpp) the trapezoid's parallel
// sides start at the boom points P_i, P_{i+1} and run along w (the sail length toward the
// non-deflected neighbour boom, L - s_i), its height is |P_{i+1} - P_i| (thesis Sec. 2.5.1). The
// booms bend in their (e_j, z) plane (a direct tendon), so w stays in-plane. Quadrants with no bent
// boom stay one flat triangle.
// Roll (all four booms twisted by the same angle about their own axes e_j, right-handed): the
// sail is attached at the spreader/cable radius l from each boom on the side of the neighbour,
// the attachment point of boom j toward boom j+1 at station s being s e_j + l (cos phi e_{j+1} +
// sin phi z) and that of boom j+1 toward j being s e_{j+1} + l (cos phi e_j - sin phi z):
//   simplified: attached at the hub and at the spreader tips only (s = L, phi = tip twist): four
//               flat triangles (Table 2.9);
//   trapezoid:  attached along the whole boom, phi(s) = phi_tip s / L, strips between the two
//               attachment lines at equal s, s from l to L (Table 2.10). Each long strip is a
//               twisted (bilinear) patch whose normal turns along it: it is integrated by a
//               4-point Gauss rule along its length (4 elements per strip), so the loads converge
//               to those of the ruled surface as strips are added (one mean normal per strip
//               left a bias of -0.33 % (SC) / -0.56 % (SPI) in the roll torque at any count).
// Loads: force and torque about the hub summed over the elements, each at its own incidence.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "engine/sail/srp.hpp"

namespace cablessail::engine::sail {

struct SailElement {
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d area_m2 = Eigen::Vector3d::Zero();  // area times the front unit normal
  // Cached |area_m2| and area_m2 / |area_m2| (set by the builders, see Finish()).
  double area = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();

  void Finish() {
    area = area_m2.norm();
    if (area > 0.0) normal = area_m2 / area;
  }
};

struct SailLoads {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_nm = Eigen::Vector3d::Zero();  // about the hub (sail centre)
  double normal_force_n = 0.0;  // propulsive force along the undeformed normal, -F.z
  double area_m2 = 0.0;         // sum of element areas
};

Eigen::Vector3d BoomAxis(int boom);    // e_j
Eigen::Vector3d BoomNormal(int boom);  // w_j = z x e_j
// Unit vector toward the sun: SIA from +z, clock angle from e_j (boom `boom`) toward w_j.
Eigen::Vector3d SunDirection(double sia_rad, double clock_rad, int boom = 0);

// A bent boom: its index and its points at stations s_i = i L / N, i = 0..N, in the sail frame.
struct BentBoom {
  int boom = 0;
  std::vector<Eigen::Vector3d> stations_m;
};

// Maps a boom-frame point (x1, x2, x3; root at the hub, undeformed along x3) of boom j into the
// sail frame: x3 -> e_j, x1 -> bend_sign z, x2 -> -bend_sign w_j (right-handed).
Eigen::Vector3d BoomToSail(const Eigen::Vector3d& boom_point, int boom, double bend_sign);

// Elements of the sail with the given booms bent (each with the same number of stations, >= 2).
// Quadrant q follows boom q if it is bent, else boom q+1 if bent, else stays flat.
std::vector<SailElement> BentSailElements(double boom_length_m, const std::vector<BentBoom>& bent);
// The same into `out` (cleared; its capacity is reused: no allocation in a loop).
void BentSailElementsInto(double boom_length_m, const std::vector<const BentBoom*>& bent,
                          std::vector<SailElement>& out);
// Roll: four twisted quadrants.
std::vector<SailElement> SimplifiedRollElements(double boom_length_m, double spreader_length_m,
                                                double tip_twist_rad);
std::vector<SailElement> TrapezoidRollElements(double boom_length_m, double spreader_length_m,
                                               double tip_twist_rad, int elements);
void TrapezoidRollElementsInto(double boom_length_m, double spreader_length_m, double tip_twist_rad,
                               int elements, std::vector<SailElement>& out);

SailLoads ComputeLoads(const std::vector<SailElement>& elements, const SrpModel& srp,
                       const Eigen::Vector3d& sun);
// ComputeLoads of BentSailElements / TrapezoidRollElements without storing the elements (the
// same elements in the same order, so the same sums).
SailLoads BentSailLoads(double boom_length_m, const std::vector<const BentBoom*>& bent,
                        const SrpModel& srp, const Eigen::Vector3d& sun);
SailLoads TrapezoidRollLoads(double boom_length_m, double spreader_length_m, double tip_twist_rad,
                             int elements, const SrpModel& srp, const Eigen::Vector3d& sun);

}  // namespace cablessail::engine::sail
