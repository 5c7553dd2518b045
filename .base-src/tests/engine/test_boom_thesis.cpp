// The thesis' tension -> (cable displacement, boom displacement) pairs (Tables 2.7, 2.8) with ccsub
// (20 disks, I = 491.53865 mm^4, tendon straight between disks). Independent re-implementations
// run 1-2 % more compliant than the thesis; the comparison is printed and held within 3 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom {
namespace {

struct ThesisPair {
  const char* table;
  const char* preset;
  double tension_n, cable_m, boom_m;
};
constexpr ThesisPair kPairs[] = {
    {"2.7", "solar_cruiser", 84.5198, 0.0123, 8.0087},
    {"2.7", "solar_polar_imager", 66.6000, 0.0233, 25.0591},
    {"2.8", "solar_cruiser", 32.4776, 0.0045, 3.1327},
    {"2.8", "solar_polar_imager", 15.8028, 0.0046, 6.3643},
};

TEST(BoomThesis, Tables27And28WithCcsub) {
  for (const auto& p : kPairs) {
    StaticsLoad load;
    load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, p.tension_n});
    const StaticsResult r =
        SolveStatics(FindBoomPreset(p.preset)->spec, load, StaticsModel::kCcsub);
    ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
    const double cable = r.tendon_displacement_m[0];
    const double boom = r.tip_deflection_m;
    std::printf(
        "Table %s %-18s %8.4f N: cable %.5f m (thesis %.4f, %+5.2f %%), boom %.4f m (thesis "
        "%.4f, %+5.2f %%)\n",
        p.table, p.preset, p.tension_n, cable, p.cable_m, 100 * (cable / p.cable_m - 1), boom,
        p.boom_m, 100 * (boom / p.boom_m - 1));
    // The thesis rounds the cable displacement to 0.1 mm: allow that on top of 3 %.
    EXPECT_NEAR(cable, p.cable_m, 0.03 * p.cable_m + 0.00005) << p.preset;
    EXPECT_NEAR(boom, p.boom_m, 0.03 * p.boom_m) << p.preset;
  }
}

// The same pairs with prb (default routing, tendon guided at every joint; the thesis' chapter 3
// fits used the PRB model): report only.
TEST(BoomThesis, Tables27And28WithPrbReport) {
  for (const auto& p : kPairs) {
    StaticsLoad load;
    load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, p.tension_n});
    const StaticsResult r = SolveStatics(FindBoomPreset(p.preset)->spec, load, StaticsModel::kPrb);
    EXPECT_TRUE(r.verdict.converged) << r.verdict.message;
    const double cable = r.tendon_displacement_m[0];
    const double boom = r.tip_deflection_m;
    std::printf(
        "Table %s prb %-18s %8.4f N: cable %.5f m (thesis %.4f, %+5.2f %%), boom %.4f m (thesis "
        "%.4f, %+5.2f %%)\n",
        p.table, p.preset, p.tension_n, cable, p.cable_m, 100 * (cable / p.cable_m - 1), boom,
        p.boom_m, 100 * (boom / p.boom_m - 1));
  }
}

// Table 4.6 (polycarbonate rod, thesis PRB via the reference code): report only. The motor angle is
// cable displacement / winch radius (0.25 in), the tension torque / winch radius. Per model: motor
// angle, tip deflection and tip angle 2 asin(qy).
TEST(BoomThesis, Table46PolycarbonateReport) {
  constexpr double kWinch = 0.25 * 0.0254;
  const double rows[8][3] = {{0.6283, 140.3526, 0.1579}, {1.2566, 270.2868, 0.3025},
                             {1.8850, 385.1375, 0.4356}, {2.5133, 481.6619, 0.5586},
                             {3.1416, 557.9021, 0.6729}, {3.7699, 613.0756, 0.7793},
                             {4.3982, 647.4245, 0.8788}, {5.0265, 662.0315, 0.9722}};
  const BoomSpec& spec = FindBoomPreset("polycarbonate_rod_3ft")->spec;
  StaticsOptions disks_only;
  disks_only.prb_routing = PrbRouting::kDisksOnly;
  struct Column {
    StaticsModel model;
    StaticsOptions options;
    const char* name;
  };
  const Column columns[] = {{StaticsModel::kCcsub, {}, "ccsub"},
                            {StaticsModel::kCosserat, {}, "cosserat"},
                            {StaticsModel::kPrb, {}, "prb"},
                            {StaticsModel::kPrb, disks_only, "prb disks_only"}};
  for (const auto& row : rows) {
    StaticsLoad load;
    load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, row[2] / kWinch});
    std::printf("Table 4.6 T %7.2f N thesis: motor %.4f rad, tip %.1f mm |", row[2] / kWinch,
                row[0], row[1]);
    for (const auto& c : columns) {
      const StaticsResult r = SolveStatics(spec, load, c.model, c.options);
      if (c.options.prb_routing == PrbRouting::kGuidedAtJoints) {
        EXPECT_TRUE(r.verdict.converged) << c.name << ": " << r.verdict.message;
      }
      std::printf(" %s %.4f rad %.1f mm %.2f deg%s |", c.name, r.tendon_displacement_m[0] / kWinch,
                  1000 * r.tip_deflection_m,
                  2.0 * std::asin(r.tip.quaternion_wxyz(2)) * 180.0 / M_PI,
                  r.verdict.converged ? "" : " (no solution)");
    }
    std::printf("\n");
  }
}

}  // namespace
}  // namespace cablessail::engine::boom
