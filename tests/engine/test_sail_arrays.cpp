// The mission check's array form of the sail loads (engine/sail/sail_arrays.hpp) against the
// element-by-element reference (SrpModel::Force on every element of BentSailElements /
// TrapezoidRollElements, sail.hpp) over SRP models, sun directions (back-lit included), bends,
// twists and strip counts: the same loads to 1e-6 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "engine/sail/mission.hpp"
#include "engine/sail/sail.hpp"
#include "engine/sail/sail_arrays.hpp"

namespace cablessail::engine::sail {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kRelative = 1e-6;

std::vector<SrpModel> Models() {
  std::vector<SrpModel> models;
  for (bool ft : {true, false}) {
    SrpModel optical;
    optical.film = *FindFilm("nea_scout_cp1");
    optical.include_transverse_force = ft;
    models.push_back(optical);
    SrpModel sd;
    sd.kind = SrpModelKind::kSpecularDiffuse;
    sd.rho_specular = 0.7;
    sd.rho_diffuse = 0.2;
    sd.include_transverse_force = ft;
    sd.distance_au = 0.6;
    models.push_back(sd);
  }
  SrpModel ideal;
  ideal.kind = SrpModelKind::kIdeal;
  ideal.eta = 1.8;
  models.push_back(ideal);
  return models;
}

std::vector<Eigen::Vector3d> Suns() {
  std::vector<Eigen::Vector3d> suns;
  for (double sia : {0.0, 17.0, 35.0, 60.0, 89.0, 120.0})
    for (double clock : {0.0, 33.0, 90.0, 210.0})
      suns.push_back(SunDirection(sia * kDeg, clock * kDeg));
  return suns;
}

// Relative to the loads; a torque that cancels to round-off (a symmetric case) against the
// round-off of its sum, 1e-12 of |F| L.
void ExpectSameLoads(const SailLoads& got, const SailLoads& ref, double L,
                     const std::string& what) {
  EXPECT_LE((got.force_n - ref.force_n).norm(), kRelative * ref.force_n.norm()) << what;
  EXPECT_LE((got.torque_nm - ref.torque_nm).norm(),
            std::max(kRelative * ref.torque_nm.norm(), 1e-12 * ref.force_n.norm() * L))
      << what;
  EXPECT_NEAR(got.normal_force_n, ref.normal_force_n, kRelative * ref.force_n.norm()) << what;
  EXPECT_NEAR(got.area_m2, ref.area_m2, kRelative * ref.area_m2) << what;
}

// A boom bent into an arc of curvature `kappa` (1/m) toward x1, with an out-of-plane drift x2
// (boom frame; x3 along the undeformed boom), sampled at n + 1 stations.
std::vector<Eigen::Vector3d> BentStations(double L, double kappa, double drift, int n) {
  std::vector<Eigen::Vector3d> p(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double s = L * i / n;
    const double x3 = kappa > 0 ? std::sin(kappa * s) / kappa : s;
    const double x1 = kappa > 0 ? (1 - std::cos(kappa * s)) / kappa : 0.0;
    p[i] = {x1, drift * s * s / (L * L), x3};
  }
  return p;
}

TEST(SailArrays, BentSailEqualsElementByElementReference) {
  for (double L : {29.0, 59.0}) {
    for (int n : {1, 7, 580}) {
      for (double kappa : {0.0, 1e-3, 2e-2}) {
        for (double drift : {0.0, 0.05}) {  // in the boom's plane (one side and its image)
          const auto stations = BentStations(L, kappa, drift, n);
          BentBoom boom0;
          boom0.boom = 0;
          for (const auto& p : stations) boom0.stations_m.push_back(BoomToSail(p, 0, +1.0));
          ElementArrays sides;
          BentBoomSidesInto(L, boom0, sides);
          for (bool both : {false, true}) {
            const auto elements =
                mission::BentSail(L, stations, both ? std::vector<int>{0, 2} : std::vector<int>{0});
            for (const auto& srp : Models())
              for (const auto& sun : Suns())
                ExpectSameLoads(BentPairLoads(L, sides, both, srp, sun),
                                ComputeLoads(elements, srp, sun), L,
                                "L " + std::to_string(L) + " n " + std::to_string(n) + " kappa " +
                                    std::to_string(kappa) + " drift " + std::to_string(drift) +
                                    " both " + std::to_string(both));
          }
        }
      }
    }
  }
}

TEST(SailArrays, TrapezoidRollEqualsElementByElementReference) {
  struct Sail {
    double L, l;
  };
  for (const Sail& sail : {Sail{29.0, 0.15}, Sail{59.0, 0.6}, Sail{5.0, 1.2}}) {
    for (int n : {1, 7, 580}) {
      for (double twist_deg : {0.0, 0.5, 6.0, -20.0, 60.0}) {
        ElementArrays quadrant;
        TrapezoidRollQuadrantInto(sail.L, sail.l, twist_deg * kDeg, n, quadrant);
        const auto elements = TrapezoidRollElements(sail.L, sail.l, twist_deg * kDeg, n);
        for (const auto& srp : Models())
          for (const auto& sun : Suns())
            ExpectSameLoads(FourQuadrantLoads(quadrant, srp, sun), ComputeLoads(elements, srp, sun),
                            sail.L,
                            "L " + std::to_string(sail.L) + " n " + std::to_string(n) + " twist " +
                                std::to_string(twist_deg));
      }
    }
  }
}

// The torque the roll check inverts, about z, alone (it is a small part of |T| at 35 deg SIA).
TEST(SailArrays, RollTorqueAboutTheSunlineAxisEqualsReference) {
  for (const auto& srp : Models()) {
    for (double sia : {0.0, 35.0}) {
      const auto sun = SunDirection(sia * kDeg, 0.0);
      ElementArrays quadrant;
      TrapezoidRollQuadrantInto(29.0, 0.15, 6.0 * kDeg, 580, quadrant);
      const double got = FourQuadrantLoads(quadrant, srp, sun).torque_nm.z();
      const double ref =
          ComputeLoads(TrapezoidRollElements(29.0, 0.15, 6.0 * kDeg, 580), srp, sun).torque_nm.z();
      EXPECT_NEAR(got, ref, kRelative * std::abs(ref)) << sia;
    }
  }
}

}  // namespace
}  // namespace cablessail::engine::sail
