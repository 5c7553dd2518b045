// Issue 9: the regimes where the engine used to be quietly wrong. Each test failed before its fix.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"
#include "engine/motor/motor_sim.hpp"
#include "engine/sail/mission.hpp"
#include "engine/sail/sail.hpp"
#include "engine/sail/srp.hpp"

namespace cablessail::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

sail::SrpModel Optical() {
  sail::SrpModel m;
  m.film = *sail::FindFilm("nea_scout_cp1");
  return m;
}

// The trapezoid roll surface integrated independently: the ruled surface x(s, v) = (1 - v) a(s) +
// v b(s) between the two attachment lines, midpoint rule on a fine ns x nv grid of flat cells.
sail::SailLoads RuledRollSurfaceLoads(double L, double l, double phi_tip, int ns, int nv,
                                      const sail::SrpModel& srp, const Eigen::Vector3d& sun) {
  using Eigen::Vector3d;
  std::vector<sail::SailElement> cells;
  cells.reserve(4 * ns * nv);
  const Vector3d z = Vector3d::UnitZ();
  for (int q = 0; q < 4; ++q) {
    const Vector3d eq = sail::BoomAxis(q), en = sail::BoomAxis(q + 1);
    const double ds = (L - l) / ns, dv = 1.0 / nv;
    for (int i = 0; i < ns; ++i) {
      const double s = l + (i + 0.5) * ds, phi = phi_tip * s / L, dphi = phi_tip / L;
      const Vector3d a = s * eq + l * (std::cos(phi) * en + std::sin(phi) * z);
      const Vector3d b = s * en + l * (std::cos(phi) * eq - std::sin(phi) * z);
      const Vector3d da = eq + l * dphi * (-std::sin(phi) * en + std::cos(phi) * z);
      const Vector3d db = en + l * dphi * (-std::sin(phi) * eq - std::cos(phi) * z);
      for (int j = 0; j < nv; ++j) {
        const double v = (j + 0.5) * dv;
        sail::SailElement e;
        e.centroid_m = (1 - v) * a + v * b;
        e.area_m2 = ((1 - v) * da + v * db).cross(b - a) * ds * dv;
        e.Finish();
        cells.push_back(e);
      }
    }
  }
  return sail::ComputeLoads(cells, srp, sun);
}

// Defect 1: one mean normal per long twisted strip biased the roll torque by +0.3 % (SC) and
// +0.5 % (SPI), and the bias did not shrink with more strips.
TEST(FidelityRoll, TrapezoidStripsConvergeToTheRuledSurface) {
  struct Craft {
    double L, l;
  };
  for (const Craft c : {Craft{29.0, 0.15}, Craft{59.0, 0.60}}) {
    for (double sia : {0.0, 35.0}) {
      const auto sun = sail::SunDirection(sia * kDeg, 0.0);
      const auto ref = RuledRollSurfaceLoads(c.L, c.l, 6 * kDeg, 1500, 200, Optical(), sun);
      for (int n : {580, 2320}) {
        const auto got = sail::TrapezoidRollLoads(c.L, c.l, 6 * kDeg, n, Optical(), sun);
        const double rel = got.torque_nm.z() / ref.torque_nm.z() - 1.0;
        std::printf("L %g SIA %g n %d: roll torque %.9e vs surface %.9e (%+.4f %%)\n", c.L, sia, n,
                    got.torque_nm.z(), ref.torque_nm.z(), 100 * rel);
        EXPECT_NEAR(rel, 0.0, 2e-4) << "L " << c.L << " SIA " << sia << " n " << n;
        EXPECT_NEAR(got.normal_force_n / ref.normal_force_n, 1.0, 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace cablessail::engine

namespace cablessail::engine::mission {
namespace {

MissionCheckSpec Craft(const std::string& name, Control control, RollMethod roll) {
  MissionCheckSpec s = SpecForSpacecraft(name);
  s.control = control;
  s.roll_method = roll;
  return s;
}

const PitchYawResult& BindingPy(const MissionCheckResult& r) {
  return r.pitch_yaw.at(r.binding_pitch_yaw);
}

// Defect 2: prb samples its backbone at the joints (not equally spaced); the stations must follow
// arc length, so a straight prb boom carries a flat sail and feels no torque.
TEST(FidelityStations, StraightPrbBoomGivesZeroTorque) {
  const auto spec = SpecForSpacecraft("solar_cruiser");
  boom::StaticsLoad load;
  load.tendons.push_back({boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, 0.0});
  const auto r = boom::SolveStatics(spec.boom, load, boom::StaticsModel::kPrb,
                                    StaticsOptionsFor(spec.boom, 580));
  ASSERT_TRUE(r.verdict.converged);
  const auto stations = StationsFromBackbone(r.backbone_m, 580);
  const auto sail = BentSail(spec.boom.length_m, stations, {0});
  for (double sia : {0.0, 35.0}) {
    const auto loads = sail::ComputeLoads(sail, spec.srp, sail::SunDirection(sia * kDeg, 0.0));
    const auto flat = sail::ComputeLoads(BentSail(spec.boom.length_m, {}, {}), spec.srp,
                                         sail::SunDirection(sia * kDeg, 0.0));
    EXPECT_NEAR(loads.torque_nm.dot(sail::BoomNormal(0)), 0.0, 1e-12 * flat.force_n.norm() * 29)
        << "SIA " << sia;
    EXPECT_NEAR(loads.area_m2, flat.area_m2, 1e-9 * flat.area_m2);
  }
  // Stations at equal arc length: each one at s_i = i L / N on the straight boom.
  for (int i = 0; i <= 580; i += 29)
    EXPECT_NEAR(stations[i].z(), spec.boom.length_m * i / 580.0, 1e-9) << i;
}

// With the stations by arc length the four models agree on the required tension to their own
// discretisation error: each model's tip deflection differs from cc's (exact for one direct
// tendon without external loads) at that tension by d, and its required tension by at most
// 1.5 d + 2e-4 (prb's joints taken as evenly spaced stations broke this at 20 disks, +0.05 %;
// with 4 disks the old code crashed).
TEST(FidelityStations, AllFourModelsAgreeOnTheRequiredTension) {
  const boom::StaticsModel models[4] = {boom::StaticsModel::kCc, boom::StaticsModel::kCcsub,
                                        boom::StaticsModel::kCosserat, boom::StaticsModel::kPrb};
  for (const char* craft : {"solar_cruiser", "solar_polar_imager"}) {
    for (int disks : {4, 20}) {
      double t[4], d[4], tip_qy = 0.0;
      for (int k = 0; k < 4; ++k) {
        auto spec = Craft(craft, Control::kAttitude, RollMethod::kNone);
        spec.boom.disk_count = disks;
        spec.boom_model = models[k];
        const auto r = RunMissionCheck(spec);
        ASSERT_TRUE(BindingPy(r).reachable) << craft << " " << boom::ModelName(models[k]);
        t[k] = *BindingPy(r).required_tension_n;
      }
      for (int k = 0; k < 4; ++k) {
        auto spec = Craft(craft, Control::kAttitude, RollMethod::kNone);
        spec.boom.disk_count = disks;
        boom::StaticsLoad load;
        load.tendons.push_back(
            {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, t[0]});
        const auto r = boom::SolveStatics(spec.boom, load, models[k]);
        d[k] = r.tip_deflection_m;
        if (k == 0) tip_qy = r.tip.quaternion_wxyz(2);
      }
      std::printf("%s, %d disks: required tension cc %.5f ccsub %.5f cosserat %.5f prb %.5f N\n",
                  craft, disks, t[0], t[1], t[2], t[3]);
      // prb's straight links (3 joints per subsegment) also carry the sail as a polyline: each
      // strip on a link has the link's slope, an O((tip angle / links)^2) change of the torque.
      const double tip_angle = 2.0 * std::asin(std::abs(tip_qy));
      const double polyline = std::pow(tip_angle / (3 * disks + 1), 2);
      for (int k = 1; k < 4; ++k) {
        const double model_error = std::abs(d[k] / d[0] - 1.0);
        const double tol = 1.5 * model_error + 2e-4 + (k == 3 ? polyline : 0.0);
        EXPECT_NEAR(t[k] / t[0], 1.0, tol)
            << craft << " " << disks << " disks, " << boom::ModelName(models[k]);
      }
    }
  }
}

// Defect 3: above ~20,000 elements the derived backbone sampling exceeded the statics limit and
// every solve failed, reported as "unreachable".
TEST(FidelityElements, ManyElementsStayReachable) {
  auto spec = Craft("solar_cruiser", Control::kStabilization, RollMethod::kNone);
  const double t580 = *BindingPy(RunMissionCheck(spec)).required_tension_n;
  spec.elements = 25000;
  const auto r = RunMissionCheck(spec);
  ASSERT_TRUE(BindingPy(r).reachable) << BindingPy(r).verdict.message;
  EXPECT_NEAR(*BindingPy(r).required_tension_n, t580, 1e-3 * t580);
  EXPECT_TRUE(spec.Validate().empty());
}

// Defect 4: a first grid point past the full-circle limit left every case "unreachable".
TEST(FidelityRootSearch, BracketsFromTheBottomAndReportsTheLargestSolvable) {
  for (auto control : {Control::kAttitude, Control::kStabilization}) {
    auto spec = Craft("solar_polar_imager", control, RollMethod::kNone);
    const auto normal = RunMissionCheck(spec);
    spec.max_tension_n = 10000.0;
    const auto wide = RunMissionCheck(spec);
    ASSERT_TRUE(wide.pass) << wide.summary;
    const auto& a = BindingPy(normal);
    const auto& b = BindingPy(wide);
    EXPECT_EQ(a.name, b.name);
    std::printf("SPI %s: %.6f N (max 100 N) vs %.6f N (max 10000 N), largest solvable %.4f N\n",
                control == Control::kAttitude ? "attitude" : "stabilisation", *a.required_tension_n,
                *b.required_tension_n, b.largest_solvable_actuation.value_or(-1));
    EXPECT_NEAR(*b.required_tension_n, *a.required_tension_n, 1e-5);
    ASSERT_TRUE(b.largest_solvable_actuation.has_value());
    EXPECT_GT(*b.largest_solvable_actuation, *b.required_tension_n);
    EXPECT_LT(*b.largest_solvable_actuation, 10000.0);
    EXPECT_NE(b.verdict.message.find("largest solvable"), std::string::npos) << b.verdict.message;
  }
  // Unreachable below the solvable limit: the verdict names the limit.
  auto spec = Craft("solar_polar_imager", Control::kAttitude, RollMethod::kNone);
  spec.max_tension_n = 10000.0;
  spec.margin = 1e4;
  const auto r = RunMissionCheck(spec);
  EXPECT_FALSE(r.pass);
  const auto& b = BindingPy(r);
  ASSERT_TRUE(b.largest_solvable_actuation.has_value());
  EXPECT_NE(b.verdict.message.find("largest solvable"), std::string::npos) << b.verdict.message;
}

// Defect 8: Table 2.3's entry-wise "combined" set is not an envelope; "envelope" checks every
// case of every set and names the one that binds.
TEST(FidelityRequirements, EnvelopeChecksEveryCaseOfEverySet) {
  auto spec = Craft("solar_polar_imager", Control::kStabilization, RollMethod::kNone);
  const auto combined = RunMissionCheck(spec);
  EXPECT_NEAR(*BindingPy(combined).required_tension_n, 16.13, 0.01);
  spec.requirements = *NamedRequirements("envelope", "solar_polar_imager");
  const auto envelope = RunMissionCheck(spec);
  const auto& b = BindingPy(envelope);
  std::printf("SPI stabilisation: combined %.4f N, envelope %.4f N at %s (%s)\n",
              *BindingPy(combined).required_tension_n, *b.required_tension_n, b.name.c_str(),
              b.requirement_source.c_str());
  EXPECT_EQ(b.name, "sia17_clock0");
  EXPECT_EQ(b.requirement_source, "sbir_2022");
  EXPECT_NEAR(*b.required_tension_n, 23.1, 0.1);
  // Every SIA of both sets is there; at a shared SIA the larger entry of the two.
  std::vector<double> sias;
  for (const auto& c : spec.requirements.cases) sias.push_back(c.sia_deg);
  EXPECT_EQ(sias, (std::vector<double>{0.0, 17.0, 35.0}));
  const auto sc = *NamedRequirements("envelope", "solar_cruiser");
  ASSERT_EQ(sc.cases.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.cases[0].pitch_yaw_torque_nm, 5.5e-4);
  EXPECT_EQ(sc.cases[0].from, "sbir_2022");
  EXPECT_EQ(sc.cases[1].from, "sbir_2022, ecf_2022");
}

}  // namespace
}  // namespace cablessail::engine::mission

namespace cablessail::engine::boom {
namespace {

using Eigen::Vector3d;

StaticsResult Solve(const BoomSpec& b, const StaticsLoad& load, StaticsModel m, int steps = 100) {
  StaticsOptions o;
  o.cosserat_steps = steps;
  return SolveStatics(b, load, m, o);
}

// Defect 5: ccsub took each subsegment's moment at its proximal disk, first-order wrong for tip
// forces and gravity. Reference: cosserat with 2000 RK4 steps (within 1e-6 of Bisshopp-Drucker,
// tests/engine/test_boom_statics.cpp), the large-deflection elastica under tip force and weight.
TEST(FidelityCcsub, TipForceAndGravityMatchTheElastica) {
  struct Case {
    const char* preset;
    bool gravity;
    double tip_force_n, g_m_s2, tolerance;
  };
  // Tolerances: second order in l = L / disks, measured error x ~2 (0.1 % at 20 disks, a few %
  // on the 3-4-disk prototypes where the proximal-disk rule gave +30-45 %).
  const Case cases[] = {
      {"solar_cruiser", false, 0.02, 0.0, 2e-3},
      {"solar_cruiser", true, 0.0, 2e-2, 2e-3},
      {"polycarbonate_rod_3ft", false, 2.0, 0.0, 0.04},
      {"polycarbonate_rod_3ft", true, 0.0, 9.81, 0.04},
      {"tape_trac_1m", false, 20.0, 0.0, 0.04},
      {"tape_trac_1m", true, 0.0, 9.81, 0.04},
      {"tape_trac_2p5m", true, 0.0, 9.81, 0.04},
  };
  for (const auto& c : cases) {
    BoomSpec b = FindBoomPreset(c.preset)->spec;
    // The TRAC preset's section area is not given (Table 2.5); a nominal 5e-5 m^2 for the weight.
    if (b.section.area_m2 <= 0.0) b.section.area_m2 = 5e-5;
    StaticsLoad load;
    load.tip_force_n = Vector3d(c.tip_force_n, 0, 0);
    if (c.gravity) load.gravity_m_s2 = Vector3d(c.g_m_s2, 0, 0);
    const auto ref = Solve(b, load, StaticsModel::kCosserat, 2000);
    const auto got = Solve(b, load, StaticsModel::kCcsub);
    ASSERT_TRUE(ref.verdict.converged) << c.preset << ": " << ref.verdict.message;
    ASSERT_TRUE(got.verdict.converged) << c.preset << ": " << got.verdict.message;
    const double rel = got.tip_deflection_m / ref.tip_deflection_m - 1.0;
    std::printf("%s %s: ccsub tip deflection %.6f m vs elastica %.6f m (%+.3f %%), %d disks\n",
                c.preset, c.gravity ? "self-weight" : "tip force", got.tip_deflection_m,
                ref.tip_deflection_m, 100 * rel, b.disk_count);
    EXPECT_NEAR(rel, 0.0, c.tolerance) << c.preset;
  }
}

TEST(FidelityCcsub, ConvergesAtSecondOrderUnderTipForce) {
  BoomSpec b = FindBoomPreset("solar_cruiser")->spec;
  StaticsLoad load;
  load.tip_force_n = Vector3d(0.02, 0, 0);
  const double ref = Solve(b, load, StaticsModel::kCosserat, 2000).tip_deflection_m;
  double previous = 0.0;
  for (int disks : {10, 20, 40}) {
    b.disk_count = disks;
    const double err = std::abs(Solve(b, load, StaticsModel::kCcsub).tip_deflection_m - ref);
    std::printf("ccsub tip force, %d disks: error %.3e m\n", disks, err);
    if (previous > 0.0) {
      EXPECT_LT(err, 0.35 * previous) << disks;  // first order would be 0.5
    }
    previous = err;
  }
}

// Defect 6: helical tendons through disk holes, straight between disks. Two opposed tendons
// (0 and 180 deg) cancel their bending; each run between disks then exerts the torque
// tau rc^2 sin(w l) / |c| (|c| the run length), against tau rc^2 w / sqrt(1 + rc^2 w^2) for a
// continuous helix: twist = -2 tau rc^2 sin(w l) L / (G J |c|) for a small twist.
TEST(FidelityHelical, TwistFollowsTheChordLawWithItsSign) {
  const BoomSpec b = FindBoomPreset("solar_cruiser")->spec;
  const double GJ = b.material.shear_modulus_pa * b.section.j_m4;
  const double rc = b.cable_radius_m, L = b.length_m, l = L / b.disk_count, tension = 0.01;
  for (double turns : {1.0, 3.0, 5.0, 7.0, 9.0, 9.9}) {
    for (auto hand : {Handedness::kRight, Handedness::kLeft}) {
      StaticsLoad load;
      for (double a : {0.0, 180.0})
        load.tendons.push_back({TendonRouting::kHelical, a, turns, hand, tension});
      const double wl =
          (hand == Handedness::kRight ? 1 : -1) * 2 * std::numbers::pi * turns / b.disk_count;
      const double chord = std::hypot(l, 2 * rc * std::sin(wl / 2));
      const double expected = -2 * tension * rc * rc * std::sin(wl) * L / (GJ * chord);
      // ccsub and disks-only prb route through the disks (guided prb through every joint too).
      for (auto m : {StaticsModel::kCcsub, StaticsModel::kPrb}) {
        StaticsOptions o;
        o.prb_routing = PrbRouting::kDisksOnly;
        const auto r = SolveStatics(b, load, m, o);
        ASSERT_TRUE(r.verdict.converged) << turns << " " << r.verdict.message;
        EXPECT_NEAR(r.tip_twist_rad / expected, 1.0, 1e-3) << ModelName(m) << " " << turns;
        EXPECT_NE(r.verdict.message.find("helical routing"), std::string::npos);
      }
    }
  }
  // Half a turn between two disks and beyond: the runs pass the boom axis; refused, by name.
  StaticsLoad load;
  load.tendons.push_back({TendonRouting::kHelical, 0.0, 10.0, Handedness::kRight, 1.0});
  const auto errors = ValidateStatics(b, load, StaticsModel::kCosserat, {});
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/load/tendons/0/helical_turns");
  EXPECT_FALSE(Solve(b, load, StaticsModel::kCcsub).verdict.converged);
}

TEST(FidelityHelical, ContinuousRoutingIsTheLimitOfManyDisks) {
  BoomSpec b = FindBoomPreset("solar_cruiser")->spec;
  StaticsLoad load;
  for (double a : {0.0, 180.0})
    load.tendons.push_back({TendonRouting::kHelical, a, 4.0, Handedness::kRight, 1.0});
  const double continuous = Solve(b, load, StaticsModel::kCosserat, 4000).tip_twist_rad;
  double previous = 1e9;
  for (int disks : {20, 40, 80, 160}) {
    b.disk_count = disks;
    const double twist = Solve(b, load, StaticsModel::kCcsub).tip_twist_rad;
    const double rel = 1.0 - twist / continuous;
    // The chord law: the disk-routed torsion is sin(w l) / (w l) of the continuous one (to
    // O(rc^2 w^2), here 1e-3 of the difference).
    const double chord = 1.0 - ChordTorsionFactor(4.0, disks);
    std::printf(
        "4 turns, %d disks: ccsub twist %.6e rad vs continuous %.6e (%.4f %%, chord law "
        "%.4f %%)\n",
        disks, twist, continuous, 100 * rel, 100 * chord);
    EXPECT_NEAR(rel, chord, 0.02 * chord) << disks;
    EXPECT_LT(rel, 0.3 * previous) << disks;
    previous = rel;
  }
}

}  // namespace
}  // namespace cablessail::engine::boom

namespace cablessail::engine::mission {
namespace {

// The tendon roll method twists the boom with the disk-routed boom model (not continuous-routing
// cosserat), and refuses windings the disks do not resolve.
TEST(FidelityHelical, TendonRollUsesTheDiskRoutedModel) {
  auto spec = SpecForSpacecraft("solar_cruiser");
  spec.control = Control::kStabilization;
  spec.roll_method = RollMethod::kTendon;
  spec.roll_helical_turns = 5.0;
  const auto r = RunMissionCheck(spec);
  const auto& roll = r.roll.at(r.binding_roll);
  ASSERT_TRUE(roll.reachable) << roll.verdict.message;
  boom::StaticsLoad load;
  load.tendons.push_back({boom::TendonRouting::kHelical, 0.0, spec.roll_helical_turns,
                          boom::Handedness::kRight, *roll.required_tension_n});
  const auto s = boom::SolveStatics(spec.boom, load, boom::StaticsModel::kCcsub);
  ASSERT_TRUE(s.verdict.converged);
  EXPECT_NEAR(std::abs(s.tip_twist_rad) / kDeg, *roll.required_twist_deg,
              1e-6 * *roll.required_twist_deg);
  spec.roll_helical_turns = 50.0;
  bool named = false;
  for (const auto& e : spec.Validate()) named = named || e.path == "/roll_helical_turns";
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace cablessail::engine::mission

namespace cablessail::engine::motor {
namespace {

bool HasWarning(const MotorRunResult& r, const std::string& text) {
  for (const auto& w : r.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

// Defect 7: the Eq 5.42 load was extrapolated silently (699 N at 100 rad) and a negative set
// point pushed with the cable (-165 N).
TEST(FidelityMotorLoad, CarriesItsFittedRangeAndGoesSlack) {
  const MotorLoad eq542 = ThesisTracBoomLoad();
  ASSERT_TRUE(eq542.fitted_range.has_value());
  // The fit's top is 85 N on the 0.25 in winch, at the thesis' set point 2.4711 rad.
  EXPECT_EQ(eq542.fitted_range->max_rad, 2.4711);
  EXPECT_NEAR(eq542.TorqueNm(eq542.fitted_range->max_rad) / ThesisWinch().radius_m, 85.0, 0.5);
  MotorRunSpec s;
  s.mode = MotorMode::kPosition;
  s.setpoint.position_rad = 2.4711;
  const auto inside = RunMotor(s);
  ASSERT_TRUE(inside.verdict.converged);
  EXPECT_FALSE(HasWarning(inside, "fitted range")) << inside.summary_text;
  s.setpoint.position_rad = 10.0;
  const auto beyond = RunMotor(s);
  EXPECT_TRUE(HasWarning(beyond, "outside the load's fitted range")) << beyond.summary_text;
  s.setpoint.position_rad = -2.0;
  const auto negative = RunMotor(s);
  ASSERT_TRUE(negative.verdict.converged) << negative.verdict.message;
  double min_tension = 1e9;
  for (const auto& p : negative.series) min_tension = std::min(min_tension, p.cable_tension_n);
  std::printf("set point -2 rad: smallest cable tension %.6g N, final position %.6g rad\n",
              min_tension, negative.summary.final_position_rad);
  EXPECT_EQ(min_tension, 0.0);
  EXPECT_TRUE(HasWarning(negative, "slack")) << negative.summary_text;
  EXPECT_NEAR(negative.summary.final_position_rad, -2.0, 1e-6);
}

}  // namespace
}  // namespace cablessail::engine::motor
