// Statics regimes where a disk-discretised model was quietly wrong (issue 25): a helical tendon
// under a large bend (ccsub's twist of the opposite sign to cosserat's), ccsub under a tip force
// or self-weight on the 3-4-disk prototypes (-1.2 ... -3.7 % from the elastica). The verdict now
// warns, names the reference and the size; where the error is below 1 % it stays silent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom {
namespace {

StaticsResult Solve(const BoomSpec& b, const StaticsLoad& load, StaticsModel m) {
  StaticsOptions o;
  o.cosserat_steps = 2000;
  return SolveStatics(b, load, m, o);
}

// The percentage the warning states ("about 157 %"), or -1 without one.
double StatedPercent(const std::string& message, const std::string& after) {
  const auto at = message.find(after);
  if (at == std::string::npos) return -1.0;
  return std::stod(message.substr(at + after.size()));
}

TEST(StaticsRegimes, HelicalTendonUnderALargeBendWarns) {
  // solar_cruiser's section bends unequally (E Ixx 124, E Iyy 85 N m^2): a quarter-turn tendon
  // bends the boom off its offset and ccsub's straight runs add a twist of their own.
  struct Case {
    double tension_n, turns, angle_deg;
    int disks;
    StaticsModel model;
  };
  const Case cases[] = {
      {10.0, 0.25, 0.0, 20, StaticsModel::kCcsub},  {100.0, 0.25, 0.0, 20, StaticsModel::kCcsub},
      {100.0, 0.1, 45.0, 20, StaticsModel::kCcsub}, {100.0, 0.75, 0.0, 20, StaticsModel::kCcsub},
      {100.0, 0.25, 0.0, 80, StaticsModel::kCcsub}, {100.0, 0.25, 0.0, 20, StaticsModel::kPrb},
  };
  for (const auto& c : cases) {
    BoomSpec sc = FindBoomPreset("solar_cruiser")->spec;
    sc.disk_count = c.disks;
    StaticsLoad load;
    load.tendons.push_back(
        {TendonRouting::kHelical, c.angle_deg, c.turns, Handedness::kRight, c.tension_n});
    const auto got = Solve(sc, load, c.model);
    const auto ref = Solve(sc, load, StaticsModel::kCosserat);
    ASSERT_TRUE(got.verdict.converged && ref.verdict.converged);
    const double error = 100.0 * std::abs(1.0 - got.tip_twist_rad / ref.tip_twist_rad);
    const double stated = StatedPercent(got.verdict.message, "to the tip twist, ");
    std::printf(
        "%g turns at %g deg, %g N, %d disks, %s: %+.5f vs cosserat %+.5f rad (%.1f %% off), "
        "stated %.1f %%\n",
        c.turns, c.angle_deg, c.tension_n, c.disks, std::string(ModelName(c.model)).c_str(),
        got.tip_twist_rad, ref.tip_twist_rad, error, stated);
    EXPECT_NE(got.verdict.message.find("warning: helical tendon under a bend"), std::string::npos)
        << got.verdict.message;
    EXPECT_NE(got.verdict.message.find("cosserat"), std::string::npos);
    // The stated share is the error less the chord law's (wl)^2 / 6 (the verdict's other note).
    EXPECT_NEAR(stated, error, 0.1 * error + 1.0) << got.verdict.message;
    EXPECT_EQ(ref.verdict.message.find("warning"), std::string::npos) << ref.verdict.message;
  }
  // At 100 N the twists have opposite signs: the regime the warning names.
  const BoomSpec sc = FindBoomPreset("solar_cruiser")->spec;
  StaticsLoad load;
  load.tendons.push_back({TendonRouting::kHelical, 0.0, 0.25, Handedness::kRight, 100.0});
  EXPECT_LT(Solve(sc, load, StaticsModel::kCcsub).tip_twist_rad *
                Solve(sc, load, StaticsModel::kCosserat).tip_twist_rad,
            0.0);
  // Whole and half turns (the mission's tendon roll is one turn) cancel: ccsub within 2 % and
  // silent; so is the quarter turn started at 45 deg on 80 disks (0.8 %).
  for (double turns : {0.5, 1.0}) {
    load.tendons[0].helical_turns = turns;
    const auto whole = Solve(sc, load, StaticsModel::kCcsub);
    EXPECT_EQ(whole.verdict.message.find("warning"), std::string::npos) << whole.verdict.message;
  }
  BoomSpec fine = sc;
  fine.disk_count = 80;
  load.tendons[0] = {TendonRouting::kHelical, 45.0, 0.25, Handedness::kRight, 100.0};
  const auto quiet = Solve(fine, load, StaticsModel::kCcsub);
  EXPECT_EQ(quiet.verdict.message.find("warning"), std::string::npos) << quiet.verdict.message;
}

TEST(StaticsRegimes, CcsubTipForceAndWeightOnFewDisksWarn) {
  struct Case {
    const char* preset;
    bool gravity;
    double load;
  };
  const Case cases[] = {
      {"solar_cruiser", false, 0.02},        {"solar_cruiser", true, 2e-2},
      {"polycarbonate_rod_3ft", false, 2.0}, {"polycarbonate_rod_3ft", true, 9.81},
      {"tape_trac_1m", false, 20.0},         {"tape_trac_1m", true, 9.81},
      {"tape_trac_2p5m", true, 9.81},
  };
  for (const auto& c : cases) {
    BoomSpec b = FindBoomPreset(c.preset)->spec;
    if (b.section.area_m2 <= 0.0) b.section.area_m2 = 5e-5;  // as FidelityCcsub
    StaticsLoad load;
    if (c.gravity)
      load.gravity_m_s2 = Eigen::Vector3d(c.load, 0, 0);
    else
      load.tip_force_n = Eigen::Vector3d(c.load, 0, 0);
    const auto got = Solve(b, load, StaticsModel::kCcsub);
    const auto ref = Solve(b, load, StaticsModel::kCosserat);
    ASSERT_TRUE(got.verdict.converged && ref.verdict.converged) << c.preset;
    const double error = 100.0 * std::abs(got.tip_deflection_m / ref.tip_deflection_m - 1.0);
    const double stated = StatedPercent(got.verdict.message, "tip deflection is about -");
    std::printf("%s %s: ccsub %.2f %% off the elastica, stated %.1f %%\n", c.preset,
                c.gravity ? "self-weight" : "tip force", error, stated);
    if (error > 1.0) {
      EXPECT_NE(got.verdict.message.find("warning: ccsub"), std::string::npos)
          << c.preset << ": " << got.verdict.message;
      EXPECT_NE(got.verdict.message.find("elastica (cosserat"), std::string::npos);
      EXPECT_GT(stated, error / 1.5) << c.preset;
      EXPECT_LT(stated, error * 1.5) << c.preset;
    } else {
      EXPECT_EQ(got.verdict.message.find("warning"), std::string::npos) << got.verdict.message;
    }
  }
}

}  // namespace
}  // namespace cablessail::engine::boom
