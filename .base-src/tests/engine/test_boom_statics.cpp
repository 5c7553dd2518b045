// Boom statics against analytic limits and across models.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom {
namespace {

using Eigen::Vector3d;

constexpr StaticsModel kAllModels[] = {StaticsModel::kCc, StaticsModel::kCcsub,
                                       StaticsModel::kCosserat, StaticsModel::kPrb};

// Unit rod: L = 1 m, E I = 1 N m^2 about both axes, G J = 1 N m^2.
BoomSpec UnitRod(int disks, double cable_radius_m = 0.01) {
  BoomSpec b;
  b.length_m = 1.0;
  b.disk_count = disks;
  b.cable_radius_m = cable_radius_m;
  b.section = ExplicitSection(1e-9, 1e-9, 1.25e-9, 1e-4);
  b.material = {"unit", 1e9, 0.8e9, 1000.0, 0.25, "test"};
  return b;
}

StaticsLoad Direct(double tension_n, double angle_deg = 0.0) {
  StaticsLoad load;
  load.tendons.push_back({TendonRouting::kDirect, angle_deg, 0.0, Handedness::kRight, tension_n});
  return load;
}

// |<q, q_ref>| = 1 for equal rotations.
double QuatDistance(const Eigen::Vector4d& q, const Eigen::Vector4d& ref) {
  return 1.0 - std::abs(q.dot(ref));
}

// Pure bending: a direct tendon makes u2 = tau rc / EI everywhere (cc exactly; cosserat exactly in
// the continuum; checked up to a full circle).
TEST(BoomStatics, PureBendingUpToFullCircle) {
  const BoomSpec rod = UnitRod(20);
  for (double theta : {0.1, 1.0, M_PI, 5.0, 2.0 * M_PI}) {
    const double tension = theta / rod.cable_radius_m;  // u = tau rc / EI, L = 1
    const double u = theta;
    const Vector3d tip_ref((1.0 - std::cos(theta)) / u, 0.0, std::sin(theta) / u);
    const Eigen::Vector4d q_ref(std::cos(theta / 2), 0, std::sin(theta / 2), 0);
    // Straight tendon between disks on the arc: sum l - 2 (1/u - rc) sin(u l / 2).
    const double seg = 1.0 / rod.disk_count;
    const double dl_ref =
        1.0 - rod.disk_count * 2.0 * (1.0 / u - rod.cable_radius_m) * std::sin(u * seg / 2.0);
    for (auto model : {StaticsModel::kCc, StaticsModel::kCosserat}) {
      StaticsOptions o;
      o.cosserat_steps = 200;
      const StaticsResult r = SolveStatics(rod, Direct(tension), model, o);
      ASSERT_TRUE(r.verdict.converged) << ModelName(model) << " " << r.verdict.message;
      EXPECT_LT((r.tip.position_m - tip_ref).norm(), 1e-7) << ModelName(model) << " " << theta;
      EXPECT_LT(QuatDistance(r.tip.quaternion_wxyz, q_ref), 1e-12) << ModelName(model);
      EXPECT_NEAR(r.tendon_displacement_m[0], dl_ref, 1e-9) << ModelName(model);
      EXPECT_NEAR(r.tip_deflection_m, std::hypot(tip_ref.x(), tip_ref.y()), 1e-7);
    }
  }
}

// ccsub's own closed form: every subsegment satisfies E I u = tau rc cos(u l / 2) (the straight
// tendon run leaves the disk at half the subsegment angle).
TEST(BoomStatics, CcsubSubsegmentEquation) {
  const BoomSpec rod = UnitRod(5);
  for (double tension : {10.0, 100.0, 400.0}) {
    const StaticsResult r = SolveStatics(rod, Direct(tension), StaticsModel::kCcsub);
    ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
    ASSERT_LE(r.verdict.residual, 1e-10);
    const double seg = 1.0 / rod.disk_count;
    for (int j = 0; j < rod.disk_count; ++j) {
      const double u = r.solver_state(3 * j + 1);
      EXPECT_NEAR(u, tension * rod.cable_radius_m * std::cos(u * seg / 2.0), 1e-10 * tension);
      EXPECT_NEAR(r.solver_state(3 * j), 0.0, 1e-12);
    }
  }
}

// Bisshopp & Drucker (1945): cantilever under a tip force of fixed direction, alpha = P L^2 / EI:
//   sqrt(alpha) = K(k) - F(k, phi1),  k = sqrt((1 + sin t0) / 2),  phi1 = asin(1 / (sqrt(2) k)),
//   axial x / L = sqrt(2 sin t0 / alpha),  deflection y / L = 1 - 2 (E(k) - E(k, phi1)) /
//   sqrt(alpha).
struct Elastica {
  double tip_angle, axial, deflection;
};
Elastica BisshoppDrucker(double alpha) {
  auto g = [&](double t0) {
    const double k = std::sqrt((1.0 + std::sin(t0)) / 2.0);
    const double phi1 = std::asin(1.0 / (std::sqrt(2.0) * k));
    return std::comp_ellint_1(k) - std::ellint_1(k, phi1) - std::sqrt(alpha);
  };
  double lo = 1e-9, hi = M_PI / 2 - 1e-12;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < 0 ? lo : hi) = mid;
  }
  const double t0 = 0.5 * (lo + hi);
  const double k = std::sqrt((1.0 + std::sin(t0)) / 2.0);
  const double phi1 = std::asin(1.0 / (std::sqrt(2.0) * k));
  return {t0, std::sqrt(2.0 * std::sin(t0) / alpha),
          1.0 - 2.0 * (std::comp_ellint_2(k) - std::ellint_2(k, phi1)) / std::sqrt(alpha)};
}

TEST(BoomStatics, BisshoppDruckerElastica) {
  // Reference values check the formula itself (Bisshopp & Drucker's table, alpha = 1: y = 0.3017).
  EXPECT_NEAR(BisshoppDrucker(1.0).deflection, 0.30172, 1e-5);
  const BoomSpec rod = UnitRod(20);
  for (double alpha : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    const Elastica ref = BisshoppDrucker(alpha);
    StaticsLoad load;
    load.tip_force_n = Vector3d(alpha, 0, 0);  // toward +x1, fixed direction
    const StaticsResult r = SolveStatics(rod, load, StaticsModel::kCosserat);
    ASSERT_TRUE(r.verdict.converged) << alpha << " " << r.verdict.message;
    EXPECT_LE(r.verdict.residual, 1e-10);
    EXPECT_NEAR(r.tip.position_m.x(), ref.deflection, 1e-6) << alpha;
    EXPECT_NEAR(r.tip.position_m.z(), ref.axial, 1e-6) << alpha;
    EXPECT_NEAR(r.tip.position_m.y(), 0.0, 1e-12);
    EXPECT_NEAR(2.0 * std::asin(r.tip.quaternion_wxyz(2)), ref.tip_angle, 1e-6) << alpha;
    // prb (20 subsegments x 4 joints) is a midpoint rule of the same elastica.
    StaticsOptions o;
    o.prb_joints_per_subsegment = 4;
    const StaticsResult p = SolveStatics(rod, load, StaticsModel::kPrb, o);
    ASSERT_TRUE(p.verdict.converged) << alpha << " " << p.verdict.message;
    EXPECT_NEAR(p.tip.position_m.x(), ref.deflection, 2e-4) << alpha;
    EXPECT_NEAR(p.tip.position_m.z(), ref.axial, 2e-4) << alpha;
    std::printf("alpha %5.1f: BD y/L %.6f x/L %.6f | cosserat %.6f %.6f | prb %.6f %.6f\n", alpha,
                ref.deflection, ref.axial, r.tip.position_m.x(), r.tip.position_m.z(),
                p.tip.position_m.x(), p.tip.position_m.z());
  }
}

// ccsub takes each subsegment's moment at its proximal disk: first-order in 1/n for a tip force.
TEST(BoomStatics, CcsubTipForceConvergesWithDisks) {
  const Elastica ref = BisshoppDrucker(2.0);
  StaticsLoad load;
  load.tip_force_n = Vector3d(2.0, 0, 0);
  double previous = 1e9;
  for (int disks : {10, 20, 40, 80}) {
    const StaticsResult r = SolveStatics(UnitRod(disks), load, StaticsModel::kCcsub);
    ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
    const double err = std::abs(r.tip.position_m.x() - ref.deflection);
    std::printf("ccsub tip force alpha 2, %d disks: y/L %.6f (BD %.6f)\n", disks,
                r.tip.position_m.x(), ref.deflection);
    EXPECT_LT(err, 0.6 * previous);
    previous = err;
  }
  EXPECT_LT(previous, 0.01 * ref.deflection);
}

// Small self-weight deflection of a cantilever: delta = w L^4 / (8 E I).
TEST(BoomStatics, GravityCantilever) {
  const BoomSpec rod = UnitRod(20);
  StaticsLoad load;
  const double w = 1000.0 * 1e-4 * 1e-3;  // rho A g with g = 1e-3 m/s^2: 1e-4 N/m
  load.gravity_m_s2 = Vector3d(1e-3, 0, 0);
  const StaticsResult r = SolveStatics(rod, load, StaticsModel::kCosserat);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  EXPECT_NEAR(r.tip.position_m.x(), w / 8.0, 1e-6 * w);
  StaticsOptions o;
  o.prb_joints_per_subsegment = 4;
  const StaticsResult p = SolveStatics(rod, load, StaticsModel::kPrb, o);
  ASSERT_TRUE(p.verdict.converged) << p.verdict.message;
  EXPECT_NEAR(p.tip.position_m.x(), w / 8.0, 1e-3 * w);
}

// Torsion: two helical tendons at 0 and 180 deg cancel their bending; the twist rate u3 solves
//   G J u3 + 2 tau rc^2 (w + u3) / sqrt(1 + rc^2 (w + u3)^2) = 0,   w = 2 pi turns / L.
TEST(BoomStatics, HelicalTorsionMatchesGJ) {
  const BoomSpec rod = UnitRod(20, 0.01);
  const double GJ = 0.8e9 * 1.25e-9;
  for (double tension : {1.0, 10.0, 50.0}) {
    for (auto hand : {Handedness::kRight, Handedness::kLeft}) {
      StaticsLoad load;
      for (double a : {0.0, 180.0})
        load.tendons.push_back({TendonRouting::kHelical, a, 1.0, hand, tension});
      const double w = (hand == Handedness::kRight ? 1.0 : -1.0) * 2.0 * M_PI;
      const double rc = rod.cable_radius_m;
      auto f = [&](double u3) {
        const double v = rc * (w + u3);
        return GJ * u3 + 2.0 * tension * rc * v / std::sqrt(1.0 + v * v);
      };
      double lo = -100, hi = 100;
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) > 0 ? hi : lo) = mid;
      }
      const double u3 = 0.5 * (lo + hi);
      const StaticsResult r = SolveStatics(rod, load, StaticsModel::kCosserat);
      ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
      EXPECT_NEAR(r.tip_twist_rad, u3 * rod.length_m, 1e-9 * std::abs(u3) + 1e-12);
      EXPECT_LT(r.tip_deflection_m, 1e-9);
      // Tip frame is a pure rotation about x3 by the twist.
      const Eigen::Vector4d q_ref(std::cos(u3 / 2), 0, 0, std::sin(u3 / 2));
      EXPECT_LT(QuatDistance(r.tip.quaternion_wxyz, q_ref), 1e-12);
      // Linear GJ estimate for small tension.
      if (tension == 1.0) {
        const double torque = 2.0 * tension * rc * rc * w / std::sqrt(1 + rc * rc * w * w);
        EXPECT_NEAR(r.tip_twist_rad, -torque * rod.length_m / GJ, 0.01 * std::abs(u3));
      }
      // cc averages the same torque at u = 0; ccsub and prb (straight runs between 20 disks)
      // approach it.
      const StaticsResult cc = SolveStatics(rod, load, StaticsModel::kCc);
      EXPECT_NEAR(cc.tip_twist_rad, u3, 0.05 * std::abs(u3));
      for (auto model : {StaticsModel::kCcsub, StaticsModel::kPrb}) {
        const StaticsResult c = SolveStatics(rod, load, model);
        ASSERT_TRUE(c.verdict.converged) << ModelName(model) << c.verdict.message;
        EXPECT_NEAR(c.tip_twist_rad, u3, 0.05 * std::abs(u3)) << ModelName(model);
        EXPECT_LT(c.tip_deflection_m, 1e-9) << ModelName(model);
      }
      // The twist sign follows the handedness.
      EXPECT_GT(-w * r.tip_twist_rad, 0.0);
    }
  }
}

// prb with disks-only routing keeps the tendon straight between disks: every span is a
// beam-column with eccentric end
// load T at offset rc. For small rotations each span turns by (T rc l / EI) tan(v) / v,
// v = (l / 2) sqrt(T / EI) (secant-formula column), against T rc l / EI for cc/ccsub.
TEST(BoomStatics, PrbSpanIsAnEccentricColumn) {
  BoomSpec rod = UnitRod(4, 1e-5);
  const double l = rod.length_m / rod.disk_count;
  for (double fraction : {0.1, 0.5, 0.8}) {
    const double tension = fraction * M_PI * M_PI / (l * l);  // fraction of the span Euler load
    const double v = 0.5 * l * std::sqrt(tension);
    const double expected = tension * rod.cable_radius_m * rod.length_m * std::tan(v) / v;
    double err[2];
    for (int i = 0; i < 2; ++i) {
      StaticsOptions o;
      o.prb_joints_per_subsegment = 16 << i;
      o.prb_routing = PrbRouting::kDisksOnly;
      const StaticsResult p = SolveStatics(rod, Direct(tension), StaticsModel::kPrb, o);
      ASSERT_TRUE(p.verdict.converged) << p.verdict.message;
      const double angle = 2.0 * std::asin(p.tip.quaternion_wxyz(2));
      err[i] = std::abs(angle - expected);
      std::printf("prb span at %.1f P_E, %d joints: tip angle %.6e, beam-column %.6e, cc %.6e\n",
                  fraction, 16 << i, angle, expected, tension * rod.cable_radius_m * rod.length_m);
    }
    EXPECT_LT(err[1], 0.35 * err[0]) << fraction;  // the chain converges (second order)
    EXPECT_LT(err[1], 5e-3 * expected) << fraction;
  }
}

// prb guided at every joint has no span column: the same rod at the same loads turns like cc,
// T rc L / EI, to the chain's second-order error, at every fraction of the span Euler load.
TEST(BoomStatics, PrbGuidedAtJointsHasNoSpanColumn) {
  BoomSpec rod = UnitRod(4, 1e-5);
  const double l = rod.length_m / rod.disk_count;
  for (double fraction : {0.1, 0.5, 0.8, 1.5, 3.0}) {
    const double tension = fraction * M_PI * M_PI / (l * l);
    const double cc = tension * rod.cable_radius_m * rod.length_m;
    const StaticsResult p = SolveStatics(rod, Direct(tension), StaticsModel::kPrb);
    ASSERT_TRUE(p.verdict.converged) << p.verdict.message;
    const double angle = 2.0 * std::asin(p.tip.quaternion_wxyz(2));
    std::printf("prb guided span at %.1f P_E: tip angle %.6e, cc %.6e\n", fraction, angle, cc);
    EXPECT_NEAR(angle, cc, 1e-3 * cc) << fraction;
  }
}

// prb guided at every joint converges to the cosserat model (continuously guided tendon) as the
// joints grow, second order.
TEST(BoomStatics, PrbGuidedConvergesToCosserat) {
  const BoomSpec& spec = FindBoomPreset("polycarbonate_rod_3ft")->spec;
  const StaticsLoad load = Direct(150.0);
  const StaticsResult c = SolveStatics(spec, load, StaticsModel::kCosserat);
  ASSERT_TRUE(c.verdict.converged);
  double previous = 1e9;
  for (int joints : {2, 4, 8, 16}) {
    StaticsOptions o;
    o.prb_joints_per_subsegment = joints;
    const StaticsResult p = SolveStatics(spec, load, StaticsModel::kPrb, o);
    ASSERT_TRUE(p.verdict.converged) << p.verdict.message;
    const double err = (p.tip.position_m - c.tip.position_m).norm();
    std::printf(
        "prb guided %2d joints: tip %.6f m (cosserat %.6f), |dp| %.3e m, cable %.6f (%.6f)\n",
        joints, p.tip_deflection_m, c.tip_deflection_m, err, p.tendon_displacement_m[0],
        c.tendon_displacement_m[0]);
    EXPECT_LT(err, 0.35 * previous) << joints;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3 * spec.length_m);
}

TEST(BoomStatics, PrbConvergesWithJoints) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  double previous_tip = 0.0, previous_change = 1e9;
  for (int joints : {2, 4, 8, 16}) {
    StaticsOptions o;
    o.prb_joints_per_subsegment = joints;
    const StaticsResult p = SolveStatics(spec, Direct(30.0), StaticsModel::kPrb, o);
    ASSERT_TRUE(p.verdict.converged) << p.verdict.message;
    if (joints > 2) {
      const double change = std::abs(p.tip_deflection_m - previous_tip);
      EXPECT_LT(change, 0.35 * previous_change) << joints;  // second order in 1/joints
      previous_change = change;
    }
    previous_tip = p.tip_deflection_m;
  }
}

TEST(BoomStatics, CcsubApproachesCcAsDisksGrow) {
  BoomSpec spec = FindBoomPreset("polycarbonate_rod_3ft")->spec;
  const StaticsLoad load = Direct(150.0);
  const StaticsResult cc = SolveStatics(spec, load, StaticsModel::kCc);
  double previous = 1e9;
  for (int disks : {4, 16, 64, 256}) {
    spec.disk_count = disks;
    const StaticsResult r = SolveStatics(spec, load, StaticsModel::kCcsub);
    ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
    const double err = (r.tip.position_m - cc.tip.position_m).norm();
    EXPECT_LT(err, 0.1 * previous) << disks;  // second order: 16x per 4x disks
    previous = err;
  }
  EXPECT_LT(previous / spec.length_m, 1e-5);
}

TEST(BoomStatics, CosseratAgreesWithCcsubForDirectTendons) {
  for (const char* name : {"solar_cruiser", "solar_polar_imager", "tape_trac_1m"}) {
    const BoomSpec& spec = FindBoomPreset(name)->spec;
    const double tension = std::string(name) == "tape_trac_1m" ? 300.0 : 50.0;
    const StaticsResult c = SolveStatics(spec, Direct(tension), StaticsModel::kCosserat);
    const StaticsResult s = SolveStatics(spec, Direct(tension), StaticsModel::kCcsub);
    ASSERT_TRUE(c.verdict.converged && s.verdict.converged);
    EXPECT_LT((c.tip.position_m - s.tip.position_m).norm(), 2e-3 * c.tip_deflection_m) << name;
    EXPECT_NEAR(c.tendon_displacement_m[0], s.tendon_displacement_m[0],
                2e-3 * c.tendon_displacement_m[0])
        << name;
  }
}

TEST(BoomStatics, Angle180MirrorsAnd90BendsTowardX2) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  for (auto model : kAllModels) {
    const StaticsResult a = SolveStatics(spec, Direct(60.0, 0.0), model);
    const StaticsResult b = SolveStatics(spec, Direct(60.0, 180.0), model);
    ASSERT_TRUE(a.verdict.converged && b.verdict.converged) << ModelName(model);
    EXPECT_GT(a.tip.position_m.x(), 1.0) << ModelName(model);
    EXPECT_GT(a.tip.quaternion_wxyz(2), 0.0) << ModelName(model);  // qy > 0
    EXPECT_NEAR(b.tip.position_m.x(), -a.tip.position_m.x(), 1e-9 * spec.length_m);
    EXPECT_NEAR(b.tip.position_m.y(), 0.0, 1e-9 * spec.length_m);
    EXPECT_NEAR(b.tip.position_m.z(), a.tip.position_m.z(), 1e-9 * spec.length_m);
    EXPECT_NEAR(b.tip.quaternion_wxyz(2), -a.tip.quaternion_wxyz(2), 1e-9);
    EXPECT_NEAR(b.tendon_displacement_m[0], a.tendon_displacement_m[0], 1e-12);
    for (std::size_t i = 0; i < a.disk_positions_m.size(); ++i)
      EXPECT_NEAR(b.disk_positions_m[i].x(), -a.disk_positions_m[i].x(), 1e-9 * spec.length_m);
    // 90 deg: bends toward +x2 (rotation about -x1), against the stiffer Lxx.
    const StaticsResult c = SolveStatics(spec, Direct(60.0, 90.0), model);
    ASSERT_TRUE(c.verdict.converged);
    EXPECT_GT(c.tip.position_m.y(), 1.0);
    EXPECT_NEAR(c.tip.position_m.x(), 0.0, 1e-9 * spec.length_m);
    EXPECT_LT(c.tip.quaternion_wxyz(1), 0.0);
    EXPECT_LT(c.tip_deflection_m, a.tip_deflection_m);
  }
}

TEST(BoomStatics, ResultShapes) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  StaticsLoad load = Direct(40.0);
  load.tendons.push_back({TendonRouting::kDirect, 180.0, 0.0, Handedness::kRight, 0.0});
  for (auto model : kAllModels) {
    const StaticsResult r = SolveStatics(spec, load, model);
    ASSERT_TRUE(r.verdict.converged) << ModelName(model);
    EXPECT_EQ(r.disk_positions_m.size(), 20u);
    EXPECT_EQ(r.tendon_displacement_m.size(), 2u);
    EXPECT_GT(r.tendon_displacement_m[0], 0.0);  // pulled in
    EXPECT_LT(r.tendon_displacement_m[1], 0.0);  // the opposite tendon pays out
    EXPECT_GE(r.backbone_m.size(), 21u);
    EXPECT_LT((r.disk_positions_m.back() - r.tip.position_m).norm(), 1e-12);
    EXPECT_NEAR(r.tip.quaternion_wxyz.norm(), 1.0, 1e-12);
    EXPECT_EQ(r.tip.AsPoseVector()(0), r.tip.position_m.x());
    // Inextensible backbone: the polyline through the samples is at most L.
    double len = 0;
    for (std::size_t i = 1; i < r.backbone_m.size(); ++i)
      len += (r.backbone_m[i] - r.backbone_m[i - 1]).norm();
    EXPECT_LE(len, spec.length_m * (1 + 1e-12));
    EXPECT_GT(len, spec.length_m * 0.999);
  }
  // Zero load: straight.
  for (auto model : kAllModels) {
    const StaticsResult r = SolveStatics(spec, {}, model);
    EXPECT_TRUE(r.verdict.converged);
    EXPECT_NEAR(r.tip.position_m.z(), spec.length_m, 1e-12);
  }
}

TEST(BoomStatics, BeyondAFullTurnIsReported) {
  const BoomSpec rod = UnitRod(20);
  const double tension = 1.2 * 2.0 * M_PI / rod.cable_radius_m;
  for (auto model : {StaticsModel::kCc, StaticsModel::kCosserat}) {
    const StaticsResult r = SolveStatics(rod, Direct(tension), model);
    EXPECT_FALSE(r.verdict.converged) << ModelName(model);
    EXPECT_NE(r.verdict.message.find("full circle"), std::string::npos);
  }
}

}  // namespace
}  // namespace cablessail::engine::boom
