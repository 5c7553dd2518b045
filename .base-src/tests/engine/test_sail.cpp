// SRP models and sail geometry: closed-form forces on a flat tilted sail, zero actuation gives zero
// torque, mirrored actuation negates it, strips converge, Brent's method.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/boom/boom.hpp"
#include "engine/common/roots.hpp"
#include "engine/sail/mission.hpp"
#include "engine/sail/sail.hpp"
#include "engine/sail/srp.hpp"

namespace cablessail::engine::sail {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SrpModel Optical(bool ft = true) {
  SrpModel m;
  m.film = *FindFilm("nea_scout_cp1");
  m.include_transverse_force = ft;
  return m;
}

// The flat square sail (four triangles), L = 29 m.
std::vector<SailElement> Flat(double L) { return BentSailElements(L, {}); }

TEST(Srp, NeaScoutNormalIncidenceCoefficient) {
  // (1 + r s) + Bf r (1 - s) + (1 - r)(ef Bf - eb Bb)/(ef + eb), Table 2.6 values.
  const double expected =
      (1 + 0.88 * 0.89) + 0.79 * 0.88 * 0.11 + 0.12 * (0.025 * 0.79 - 0.27 * 0.67) / (0.025 + 0.27);
  EXPECT_NEAR(Optical().NormalCoefficient(1.0), expected, 1e-15);
  EXPECT_NEAR(expected, 1.794, 5e-4);  // the notes' check value
  EXPECT_EQ(Optical().TransverseCoefficient(1.0), 0.0);
}

TEST(Srp, PressureScalesWithInverseSquareDistance) {
  SrpModel m = Optical();
  m.distance_au = 0.5;
  EXPECT_DOUBLE_EQ(m.PressurePa(), 4 * kSolarPressureAt1AuPa);
}

TEST(Sail, FlatTiltedSailMatchesClosedForm) {
  const double L = 29.0, area = 2 * L * L;
  for (double sia : {0.0, 20.0, 35.0, 60.0}) {
    for (double clock : {0.0, 90.0, 33.0}) {
      const Eigen::Vector3d u = SunDirection(sia * kDeg, clock * kDeg);
      const double c = std::cos(sia * kDeg), s = std::sin(sia * kDeg);
      // Optical (Eq 2.9-2.10): F = -P A [Fn z + Ft t], t the in-plane direction toward the sun.
      const SrpModel m = Optical();
      const double P = m.PressurePa();
      const auto& f = m.film;
      const double fn = (1 + f.r * f.s) * c * c + f.bf * f.r * (1 - f.s) * c +
                        (1 - f.r) * (f.ef * f.bf - f.eb * f.bb) / (f.ef + f.eb) * c;
      const double ft = (1 - f.r * f.s) * c * s;
      const auto loads = ComputeLoads(Flat(L), m, u);
      EXPECT_NEAR(loads.normal_force_n, P * area * fn, 1e-12 * P * area);
      Eigen::Vector3d t(u.x(), u.y(), 0.0);
      if (t.norm() > 0) t.normalize();
      const Eigen::Vector3d expected = -P * area * (fn * Eigen::Vector3d::UnitZ() + ft * t);
      EXPECT_LT((loads.force_n - expected).norm(), 1e-12 * P * area) << sia << " " << clock;
      EXPECT_LT(loads.torque_nm.norm(), 1e-12 * P * area * L);
      // Ideal (Eq 2.4): eta P A cos^2 along the normal.
      SrpModel ideal;
      ideal.kind = SrpModelKind::kIdeal;
      ideal.eta = 1.8;
      const auto li = ComputeLoads(Flat(L), ideal, u);
      EXPECT_LT((li.force_n + 1.8 * P * area * c * c * Eigen::Vector3d::UnitZ()).norm(),
                1e-12 * P * area);
      // Specular/diffuse (Eq 2.7-2.8).
      SrpModel sd;
      sd.kind = SrpModelKind::kSpecularDiffuse;
      sd.rho_specular = 0.8;
      sd.rho_diffuse = 0.1;
      const auto ls = ComputeLoads(Flat(L), sd, u);
      const Eigen::Vector3d es =
          -P * area *
          (((1.8) * c * c + 2.0 / 3.0 * 0.1 * c) * Eigen::Vector3d::UnitZ() + (0.2 * c * s) * t);
      EXPECT_LT((ls.force_n - es).norm(), 1e-12 * P * area);
    }
  }
}

TEST(Sail, StripsOfAStraightBoomSumToTheFlatSail) {
  const double L = 29.0;
  std::vector<Eigen::Vector3d> straight;
  for (int i = 0; i <= 580; ++i) straight.push_back({0, 0, L * i / 580.0});
  const auto strips = mission::BentSail(L, straight, {0, 2});
  EXPECT_EQ(strips.size(), 4u * 580u);
  const auto u = SunDirection(35 * kDeg, 20 * kDeg);
  const auto a = ComputeLoads(strips, Optical(), u), b = ComputeLoads(Flat(L), Optical(), u);
  EXPECT_NEAR(a.area_m2, 2 * L * L, 1e-9);
  EXPECT_LT((a.force_n - b.force_n).norm(), 1e-12 * b.force_n.norm());
  EXPECT_LT(a.torque_nm.norm(), 1e-12 * b.force_n.norm() * L);  // zero actuation: zero torque
}

boom::StaticsResult Bend(double tension, int elements) {
  const auto& spec = boom::FindBoomPreset("solar_cruiser")->spec;
  boom::StaticsLoad load;
  load.tendons.push_back(
      {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, tension});
  return boom::SolveStatics(spec, load, boom::StaticsModel::kCcsub,
                            mission::StaticsOptionsFor(spec, elements));
}

TEST(Sail, ZeroTensionGivesZeroTorque) {
  const auto r = Bend(0.0, 580);
  ASSERT_TRUE(r.verdict.converged);
  const auto st = mission::StationsFromBackbone(r.backbone_m, 580);
  for (double sia : {0.0, 35.0}) {
    const auto loads =
        ComputeLoads(mission::BentSail(29.0, st, {0}), Optical(), SunDirection(sia * kDeg, 0.0));
    EXPECT_LT(loads.torque_nm.norm(), 1e-15);
  }
  // Roll: no twist, no torque.
  const auto u = SunDirection(35 * kDeg, 0.0);
  EXPECT_LT(ComputeLoads(TrapezoidRollElements(29, 0.15, 0.0, 580), Optical(), u).torque_nm.norm(),
            1e-15);
  EXPECT_LT(ComputeLoads(SimplifiedRollElements(29, 0.15, 0.0), Optical(), u).torque_nm.norm(),
            1e-15);
}

TEST(Sail, MirroredBendingNegatesTorque) {
  const auto r = Bend(40.0, 580);
  ASSERT_TRUE(r.verdict.converged);
  const auto st = mission::StationsFromBackbone(r.backbone_m, 580);
  const auto sun = SunDirection(0.0, 0.0);
  const auto plus = ComputeLoads(mission::BentSail(29.0, st, {0}), Optical(), sun);
  const auto minus = ComputeLoads(mission::BentSail(29.0, st, {2}), Optical(), sun);
  ASSERT_GT(std::abs(plus.torque_nm.y()), 1e-4);
  EXPECT_NEAR(minus.torque_nm.y(), -plus.torque_nm.y(), 1e-12 * std::abs(plus.torque_nm.y()));
  EXPECT_NEAR(minus.normal_force_n, plus.normal_force_n, 1e-12 * plus.normal_force_n);
  // Sun mirrored with the bending at 35 deg SIA (clock 0 for boom 0 is clock 180 for boom 2).
  const auto p35 =
      ComputeLoads(mission::BentSail(29.0, st, {0}), Optical(), SunDirection(35 * kDeg, 0.0));
  const auto m35 = ComputeLoads(mission::BentSail(29.0, st, {2}), Optical(),
                                SunDirection(35 * kDeg, 180 * kDeg));
  EXPECT_NEAR(m35.torque_nm.y(), -p35.torque_nm.y(), 1e-12 * std::abs(p35.torque_nm.y()));
  // Roll: twisting the other way negates the roll torque at 0 deg SIA.
  const auto tp = ComputeLoads(TrapezoidRollElements(29, 0.15, 0.1, 580), Optical(), sun);
  const auto tm = ComputeLoads(TrapezoidRollElements(29, 0.15, -0.1, 580), Optical(), sun);
  ASSERT_GT(std::abs(tp.torque_nm.z()), 1e-6);
  EXPECT_NEAR(tm.torque_nm.z(), -tp.torque_nm.z(), 1e-12 * std::abs(tp.torque_nm.z()));
}

TEST(Sail, TorqueConvergesWithElements) {
  // 58 / 580 / 5800 strips at 84.5 N, 35 deg SIA at 90 deg clock (the thesis' binding case).
  double torque[3];
  const int counts[3] = {58, 580, 5800};
  for (int k = 0; k < 3; ++k) {
    const auto r = Bend(84.5, counts[k]);
    ASSERT_TRUE(r.verdict.converged);
    const auto st = mission::StationsFromBackbone(r.backbone_m, counts[k]);
    torque[k] = std::abs(ComputeLoads(mission::BentSail(29.0, st, {0}), Optical(),
                                      SunDirection(35 * kDeg, 90 * kDeg))
                             .torque_nm.y());
  }
  std::printf("torque at 84.5 N: 58 %.8e, 580 %.8e, 5800 %.8e N m\n", torque[0], torque[1],
              torque[2]);
  EXPECT_NEAR(torque[0], torque[2], 1e-3 * torque[2]);
  EXPECT_NEAR(torque[1], torque[2], 1e-3 * torque[2]);
  double roll[3];
  for (int k = 0; k < 3; ++k)
    roll[k] = std::abs(ComputeLoads(TrapezoidRollElements(29, 0.15, 6 * kDeg, counts[k]), Optical(),
                                    SunDirection(35 * kDeg, 0.0))
                           .torque_nm.z());
  EXPECT_NEAR(roll[0], roll[2], 1e-3 * roll[2]);
  EXPECT_NEAR(roll[1], roll[2], 1e-3 * roll[2]);
}

TEST(Roots, BrentFindsBracketedRootAndRefusesUnbracketed) {
  int calls = 0;
  auto f = [&](double x) {
    ++calls;
    return x * x * x - 2.0;
  };
  const auto r = FindRootBrent(f, 0.0, 2.0, -2.0, 6.0, 1e-12);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, std::cbrt(2.0), 1e-11);
  EXPECT_LT(calls, 20);
  const auto bad = FindRootBrent(f, 2.0, 3.0, 6.0, 25.0, 1e-12);
  EXPECT_FALSE(bad.converged);
  EXPECT_NE(bad.message.find("not bracketed"), std::string::npos);
}

}  // namespace
}  // namespace cablessail::engine::sail
