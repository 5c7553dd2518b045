// Every model converges, with the tight default residual, over the ranges a user will ask:
// solar_cruiser 0-100 N, solar_polar_imager 0-80 N, polycarbonate_rod_3ft 0-200 N,
// tape_trac_2p5m 0-2500 N, one direct tendon, cold start and warm-started sweeps (prb with its
// default routing, the tendon guided at every joint).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom {
namespace {

struct Range {
  const char* preset;
  double max_tension_n;
};
constexpr Range kRanges[] = {{"solar_cruiser", 100.0},
                             {"solar_polar_imager", 80.0},
                             {"polycarbonate_rod_3ft", 200.0},
                             {"tape_trac_2p5m", 2500.0}};

void ExpectGood(const StaticsResult& r, const StaticsOptions& o, const std::string& what) {
  EXPECT_TRUE(r.verdict.converged) << what << ": " << r.verdict.message;
  EXPECT_LE(r.verdict.residual, o.residual_tolerance) << what;
  EXPECT_TRUE(r.tip.position_m.allFinite() && r.tip.quaternion_wxyz.allFinite()) << what;
  EXPECT_TRUE(std::isfinite(r.tip_deflection_m) && std::isfinite(r.tendon_displacement_m[0]))
      << what;
}

// Euler load of one span between disks (pinned ends): pi^2 E Iyy / l^2.
double SpanEulerLoad(const BoomSpec& spec) {
  const double l = spec.length_m / spec.disk_count;
  return M_PI * M_PI * spec.material.youngs_modulus_pa * spec.section.i_yy_m4 / (l * l);
}

class BoomRobustness : public ::testing::TestWithParam<StaticsModel> {};

TEST_P(BoomRobustness, ColdAndWarmOverThesisRanges) {
  const StaticsModel model = GetParam();
  const StaticsOptions options;
  const int points = 41;
  for (const auto& range : kRanges) {
    const BoomSpec& spec = FindBoomPreset(range.preset)->spec;
    StaticsResult previous;
    bool have_previous = false;
    for (int i = 0; i < points; ++i) {
      const double tension = range.max_tension_n * i / (points - 1);
      StaticsLoad load;
      load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, tension});
      const std::string what = std::string(range.preset) + " " + std::to_string(tension) + " N";
      const StaticsResult cold = SolveStatics(spec, load, model, options);
      const StaticsResult warm =
          SolveStatics(spec, load, model, options, have_previous ? &previous : nullptr);
      ExpectGood(cold, options, what + " cold");
      ExpectGood(warm, options, what + " warm");
      // Same equilibrium either way (the solution is unique on these ranges for these models).
      EXPECT_LT((warm.tip.position_m - cold.tip.position_m).norm(), 1e-8 * spec.length_m) << what;
      // More tension, more deflection and more cable pulled in (monotone on these ranges).
      if (have_previous) {
        EXPECT_GT(warm.tendon_displacement_m[0], previous.tendon_displacement_m[0]) << what;
      }
      previous = warm;
      have_previous = true;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, BoomRobustness,
                         ::testing::Values(StaticsModel::kCc, StaticsModel::kCcsub,
                                           StaticsModel::kCosserat, StaticsModel::kPrb),
                         [](const auto& info) { return std::string(ModelName(info.param)); });

// prb with the tendon straight from disk to disk (Rao et al.'s loading): every span between disks
// is an eccentrically loaded column. Below half the span's Euler load it converges tightly, cold
// and warm alike; at and beyond the chain's span buckling load (0.91 of pi^2 E I / l^2 for 3
// joints) the verdict must say the backbone buckles between disks, never report a converged
// post-buckled shape, and never give a NaN.
TEST(BoomRobustness, PrbDisksOnlyIsABeamColumn) {
  StaticsOptions options;
  options.prb_routing = PrbRouting::kDisksOnly;
  const int points = 41;
  for (const auto& range : kRanges) {
    const BoomSpec& spec = FindBoomPreset(range.preset)->spec;
    const double euler = SpanEulerLoad(spec);
    StaticsResult previous;
    bool have_previous = false;
    int beyond = 0;
    for (int i = 0; i < points; ++i) {
      const double tension = range.max_tension_n * i / (points - 1);
      StaticsLoad load;
      load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, tension});
      const std::string what = std::string(range.preset) + " " + std::to_string(tension) + " N";
      const StaticsResult cold = SolveStatics(spec, load, StaticsModel::kPrb, options);
      const StaticsResult warm = SolveStatics(spec, load, StaticsModel::kPrb, options,
                                              have_previous ? &previous : nullptr);
      for (const auto* r : {&cold, &warm}) {
        EXPECT_TRUE(r->tip.position_m.allFinite()) << what;
        EXPECT_TRUE(std::isfinite(r->tip_deflection_m)) << what;
      }
      if (tension <= 0.5 * euler) {
        ExpectGood(cold, options, what + " cold");
        ExpectGood(warm, options, what + " warm");
        EXPECT_LT((warm.tip.position_m - cold.tip.position_m).norm(), 1e-8 * spec.length_m) << what;
        previous = warm;
        have_previous = true;
      } else if (tension >= euler) {
        ++beyond;
        for (const auto* r : {&cold, &warm}) {
          EXPECT_FALSE(r->verdict.converged) << what;
          EXPECT_NE(r->verdict.message.find("buckles between disks"), std::string::npos)
              << what << ": " << r->verdict.message;
        }
      } else {
        // Between: a converged answer must be a tight, stable one.
        for (const auto* r : {&cold, &warm})
          if (r->verdict.converged) {
            EXPECT_LE(r->verdict.residual, options.residual_tolerance) << what;
          } else {
            EXPECT_FALSE(r->verdict.message.empty()) << what;
          }
      }
    }
    std::printf("%s: span Euler load %.1f N, %d points at or beyond it flagged\n", range.preset,
                euler, beyond);
  }
}

// Tendons together with tip loads and gravity (cosserat, ccsub, prb), cold start.
TEST(BoomRobustness, TendonWithTipLoadsAndGravity) {
  BoomSpec spec = FindBoomPreset("polycarbonate_rod_3ft")->spec;
  for (auto model : {StaticsModel::kCcsub, StaticsModel::kCosserat, StaticsModel::kPrb}) {
    for (double tension : {0.0, 50.0, 150.0}) {
      StaticsLoad load;
      load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, tension});
      load.tendons.push_back({TendonRouting::kHelical, 90.0, 1.0, Handedness::kRight, tension / 2});
      load.gravity_m_s2 = Eigen::Vector3d(-9.81, 0, 0);
      load.tip_force_n = Eigen::Vector3d(0.5, 1.0, -0.5);
      load.tip_moment_nm = Eigen::Vector3d(0.0, 0.05, 0.02);
      const StaticsOptions o;
      const StaticsResult r = SolveStatics(spec, load, model, o);
      ExpectGood(r, o, std::string(ModelName(model)) + " " + std::to_string(tension));
    }
  }
}

}  // namespace
}  // namespace cablessail::engine::boom
