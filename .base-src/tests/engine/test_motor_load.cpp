// Load fits from a boom sweep (thesis §5.6) and the thesis' polycarbonate load in position control.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/boom/boom.hpp"
#include "engine/motor/boom_load.hpp"
#include "engine/motor/motor_load.hpp"

namespace m = cablessail::engine::motor;

TEST(MotorLoad, FitRecoversEq542FromASyntheticSweep) {
  // Tension sweep 0–85 N is not needed: build cable changes on Chebyshev nodes of p in (0, 2.6).
  const double r = 0.00635;
  const std::vector<double> c = {-1.4047e-4, 0.2985, -0.0414, 0.0037};
  m::BoomSweep sweep;
  const int n = 341;
  for (int k = 1; k <= n; ++k) {
    const double p = 1.3 + 1.3 * std::cos((2.0 * k - 1.0) * m::kPi / (2.0 * n));
    const double tl = c[0] + c[1] * p + c[2] * p * p + c[3] * p * p * p;
    sweep.cable_change_m.push_back(p * r);
    sweep.tension_n.push_back(tl / r);
    sweep.tip_deflection_m.push_back(0.5 * tl + 0.25 * tl * tl);
  }
  const m::LoadFit cubic = m::FitLoadFromBoomSweep(sweep, r, 3, 0.4);
  ASSERT_TRUE(cubic.verdict.converged) << cubic.verdict.message;
  ASSERT_EQ(cubic.load.torque_poly_nm.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(cubic.load.torque_poly_nm[k], c[k], 1e-10) << k;
  EXPECT_LT(cubic.torque.rmse, 1e-12);
  EXPECT_NEAR(cubic.torque.r_squared, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(cubic.load.cable_stretch_ratio, 0.4);
  ASSERT_EQ(cubic.load.tip_deflection_poly_m.size(), 4u);
  EXPECT_NEAR(cubic.load.tip_deflection_poly_m[1], 0.5, 1e-8);
  EXPECT_NEAR(cubic.load.tip_deflection_poly_m[2], 0.25, 1e-7);
  // Order 6 (as §5.6) fits the cubic with vanishing higher terms.
  const m::LoadFit six = m::FitLoadFromBoomSweep(sweep, r);
  ASSERT_TRUE(six.verdict.converged);
  ASSERT_EQ(six.load.torque_poly_nm.size(), 7u);
  EXPECT_LT(six.torque.max_abs_error, 1e-10);
  EXPECT_NEAR(six.load.torque_poly_nm[6], 0.0, 1e-8);
}

TEST(MotorLoad, FitFailsHonestly) {
  m::BoomSweep sweep;
  sweep.cable_change_m = {0.01, 0.01, 0.01, 0.01};
  sweep.tension_n = {1, 2, 3, 4};
  EXPECT_FALSE(m::FitLoadFromBoomSweep(sweep, 0.00635, 2).verdict.converged);  // rank deficient
  sweep.tension_n = {1, 2};
  const m::LoadFit f = m::FitLoadFromBoomSweep(sweep, 0.00635, 2);
  EXPECT_FALSE(f.verdict.converged);
  EXPECT_FALSE(f.verdict.message.empty());
  EXPECT_FALSE(m::FitLoadFromBoomSweep(m::BoomSweep{}, 0.00635, 6).verdict.converged);
}

TEST(MotorLoad, PolycarbonateSetPointsHeldInPositionControl) {
  // Thesis Table 5.8 (simulated deflection, mean over 12–14 s) and Table 5.9's ratios against the
  // experimental deflections of Table 5.8. Comparisons, not tuning: nothing here is fitted.
  const double thesis_sim_mm[] = {270.3179, 481.6845, 613.0873};
  const double experiment_mm[] = {45.17, 162.17, 323.97};
  int i = 0;
  for (const auto& entry : m::kThesisStretchRatios) {
    m::MotorRunSpec s;
    s.mode = m::MotorMode::kPosition;
    s.setpoint.position_rad = entry.setpoint_rad;
    s.load = m::ThesisPolycarbonateLoad();
    const m::MotorRunResult r = m::RunMotor(s);
    ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
    EXPECT_LT(std::abs(r.summary.final_position_error_rad), 1e-6) << entry.setpoint_rad;
    ASSERT_TRUE(r.series.back().tip_deflection_m.has_value());
    EXPECT_NEAR(*r.series.back().tip_deflection_m * 1e3, thesis_sim_mm[i], 2e-3 * thesis_sim_mm[i]);
    s.load.cable_stretch_ratio = entry.ratio;
    const m::MotorRunResult rs = m::RunMotor(s);
    EXPECT_NEAR(*rs.series.back().tip_deflection_m * 1e3, experiment_mm[i],
                1e-2 * experiment_mm[i]);
    ++i;
  }
}

// §5.6 from the statics engine, small deflection, cc model: a direct tendon at radius r bends the
// boom to κ = T r / EI. Straight between disks l = L / n apart it pulls in
//   Δc = n · [l − 2 (1/κ − r) sin(κ l / 2)] = a T + b T² + O(T³),  a = r² L / EI,
//   b = (r / EI)² l² L / 24  (the chord of each segment is shorter than its arc),
// so with p = Δc / r_w the load is Tl = r_w T = (r_w² / a) p − (b r_w³ / a³) p² + O(p³).
TEST(BoomLoad, SmallDeflectionLoadIsBeamTheoryWithTheChordCorrection) {
  const auto* preset = cablessail::engine::boom::FindBoomPreset("solar_cruiser");
  ASSERT_NE(preset, nullptr);
  const auto& boom = preset->spec;
  const double r_w = 0.00635;
  m::BoomLoadSpec spec{boom, cablessail::engine::boom::StaticsModel::kCc, {}, r_w, 2, 0.5};
  for (int k = 10; k >= 0; --k) spec.tensions_n.push_back(0.2 * k);  // descending: swept ascending
  const m::BoomLoad load = m::LoadFromBoomStatics(spec);
  ASSERT_TRUE(load.verdict.converged) << load.verdict.message;
  ASSERT_TRUE(load.fit);
  ASSERT_EQ(load.sweep.tension_n.size(), 11u);
  EXPECT_TRUE(std::is_sorted(load.sweep.tension_n.begin(), load.sweep.tension_n.end()));
  const double ei = boom.material.youngs_modulus_pa * boom.section.i_yy_m4;
  const double r = boom.cable_radius_m, length = boom.length_m;
  const double l = length / boom.disk_count;
  const double a = r * r * length / ei, b = (r / ei) * (r / ei) * l * l * length / 24.0;
  const auto& c = load.fit->load.torque_poly_nm;
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0], 0.0, 1e-6 * 2.0 * r_w);  // zero load at zero stroke, to the O(p³) residual
  EXPECT_NEAR(c[1] / (r_w * r_w / a), 1.0, 1e-4);
  EXPECT_NEAR(c[2] / (-b * r_w * r_w * r_w / (a * a * a)), 1.0, 0.02);
  EXPECT_DOUBLE_EQ(load.fit->load.cable_stretch_ratio, 0.5);
}

TEST(BoomLoad, AFailedStaticsPointIsTheVerdictAndNoFitIsMade) {
  m::BoomLoadSpec spec{cablessail::engine::boom::FindBoomPreset("solar_polar_imager")->spec,
                       cablessail::engine::boom::StaticsModel::kCcsub,
                       {5, 10, 1e6},
                       0.00635,
                       6,
                       1.0};
  const m::BoomLoad load = m::LoadFromBoomStatics(spec);
  EXPECT_FALSE(load.verdict.converged);
  EXPECT_FALSE(load.fit);
  EXPECT_NE(load.verdict.message.find("did not converge at 1e+06 N"), std::string::npos)
      << load.verdict.message;
  EXPECT_EQ(load.sweep.tension_n.size(), 2u) << "the points before the failure are kept";
}
