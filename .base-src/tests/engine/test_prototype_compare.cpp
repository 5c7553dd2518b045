#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/boom/boom.hpp"
#include "engine/prototype/measurements.hpp"
#include "engine/prototype/prototype_compare.hpp"

namespace cablessail::engine::prototype {
namespace {

TEST(PrototypeData, LoadsWithProvenance) {
  const auto rod = FindPrototypeData("polycarbonate_rod_3ft");
  ASSERT_TRUE(rod.has_value());
  ASSERT_EQ(rod->measured.size(), 8u);
  EXPECT_EQ(rod->thesis_simulated.size(), 8u);
  EXPECT_EQ(rod->thesis_at_measured_torque.size(), 8u);
  EXPECT_EQ(rod->thesis_stretch.size(), 3u);
  EXPECT_NEAR(rod->winch_radius_m, 0.00635, 1e-12);
  EXPECT_NEAR(rod->measured[7].tip_deflection_m, 0.47889, 1e-12);  // Table 4.8, mm -> m
  EXPECT_NE(rod->provenance.find("Table 4.8"), std::string::npos);
  // Motor angle = set point in rad (0.1 rev steps), within the measurement's 0.02 %.
  for (size_t i = 0; i < 8; ++i)
    EXPECT_NEAR(rod->measured[i].motor_rad, rod->set_points_rev[i] * 2 * std::numbers::pi, 1e-3);
  for (const auto& name : PrototypeNames()) {
    const auto d = FindPrototypeData(name);
    ASSERT_TRUE(d.has_value()) << name;
    EXPECT_NE(boom::FindBoomPreset(name), nullptr) << name;
    EXPECT_FALSE(d->provenance.empty());
  }
  EXPECT_TRUE(FindPrototypeData("tape_trac_2p5m")->measured.empty());
  EXPECT_FALSE(FindPrototypeData("nope").has_value());
}

CompareSpec RodSpec() {
  const auto data = *FindPrototypeData("polycarbonate_rod_3ft");
  CompareSpec s;
  s.boom = boom::FindBoomPreset("polycarbonate_rod_3ft")->spec;
  s.winch_radius_m = data.winch_radius_m;
  s.set_points_rev = data.set_points_rev;
  s.sweep_max_tension_n = data.thesis_sweep_max_tension_n;
  s.sweep_points = 201;
  s.cable_free_length_m = s.boom.length_m;
  s.measured = data.measured;
  return s;
}

// Thesis §4.4: the model at the set points over-predicts tip deflection and torque badly; at
// the measured torques the tip deflections come much closer and the motor angle falls short of
// the measured one (cable stretch).
TEST(PrototypeCompare, ReproducesTheSignAndSizeOfTheThesisDisagreement) {
  const auto data = *FindPrototypeData("polycarbonate_rod_3ft");
  const auto r = RunPrototypeCompare(RodSpec());
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  ASSERT_EQ(r.at_set_points.size(), 8u);
  double ours = 0.0, thesis = 0.0;
  for (size_t i = 0; i < 8; ++i) {
    const auto& p = r.at_set_points[i];
    ASSERT_TRUE(p.solved) << p.message;
    EXPECT_NEAR(p.motor_rad, data.set_points_rev[i] * 2 * std::numbers::pi, 1e-8);
    EXPECT_GT(p.tip_deflection_m, data.measured[i].tip_deflection_m) << i;
    EXPECT_GT(p.torque_nm, data.measured[i].torque_nm) << i;
    ours += p.tip_deflection_m - data.measured[i].tip_deflection_m;
    thesis += data.thesis_simulated[i].tip_deflection_m - data.measured[i].tip_deflection_m;
  }
  EXPECT_GT(ours, thesis / 1.5);
  EXPECT_LT(ours, thesis * 1.5);
  double at_torque = 0.0;
  for (size_t i = 0; i < 8; ++i) {
    const auto& p = r.at_measured_torques[i];
    ASSERT_TRUE(p.solved);
    EXPECT_LT(p.motor_rad, data.measured[i].motor_rad) << i;
    at_torque += std::abs(p.tip_deflection_m - data.measured[i].tip_deflection_m);
    // Table 4.9 is the thesis' model at the same torques: the same picture within its model gap.
    EXPECT_NEAR(p.motor_rad, data.thesis_at_measured_torque[i].motor_rad,
                0.1 * data.thesis_at_measured_torque[i].motor_rad + 0.01);
  }
  EXPECT_LT(at_torque, 0.25 * ours);
  // The sweep's torque column is its tension at the winch radius, row by row.
  ASSERT_EQ(r.sweep_torque_nm.size(), r.sweep_tension_n.size());
  for (size_t k = 0; k < r.sweep_tension_n.size(); ++k)
    EXPECT_DOUBLE_EQ(r.sweep_torque_nm[k], r.sweep_tension_n[k] * data.winch_radius_m) << k;
  // Table 5.9: the position ratio is below 1 and grows with the set point.
  ASSERT_EQ(r.position_ratio.size(), 8u);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_TRUE(r.stretch_points[i].solved);
    EXPECT_LT(r.position_ratio[i], 1.0);
    if (i > 0) {
      EXPECT_GT(r.position_ratio[i], r.position_ratio[i - 1]);
    }
  }
  for (const auto& t : data.thesis_stretch) {
    const size_t i =
        static_cast<size_t>(std::lround(t.set_point_rad / (0.2 * std::numbers::pi))) - 1;
    EXPECT_NEAR(r.position_ratio[i], t.position_ratio, 0.15 * t.position_ratio) << i;
  }
}

TEST(PrototypeCompare, ElasticCableLawExplainsMostOfTheGap) {
  const auto data = *FindPrototypeData("polycarbonate_rod_3ft");
  const auto r = RunPrototypeCompare(RodSpec());
  const auto& e = r.elastic;
  ASSERT_TRUE(e.valid) << e.message;
  EXPECT_GT(e.compliance_m_per_n, 0.0);
  EXPECT_GT(e.ea_n, 0.0);
  EXPECT_LE(e.stretch_rms_residual_m, e.stretch_rms_residual_no_slack_m);
  double rms_set = 0.0;
  for (size_t i = 0; i < 8; ++i)
    rms_set += std::pow(r.at_set_points[i].tip_deflection_m - data.measured[i].tip_deflection_m, 2);
  rms_set = std::sqrt(rms_set / 8);
  EXPECT_LT(e.tip_rms_residual_m, 0.25 * rms_set);
}

TEST(PrototypeCompare, TapeBoomsRunWithoutMeasurements) {
  CompareSpec s;
  s.boom = boom::FindBoomPreset("tape_trac_1m")->spec;
  s.sweep_max_tension_n = FindPrototypeData("tape_trac_1m")->thesis_sweep_max_tension_n;
  s.sweep_points = 101;
  const auto r = RunPrototypeCompare(s);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  // The 1 m tape needs more than the 2.5 m boom's 2500 N for 0.8 rev: the sweep range grows.
  EXPECT_GT(r.sweep_max_tension_n, 2500.0);
  for (const auto& p : r.at_set_points) EXPECT_TRUE(p.solved) << p.message;
  EXPECT_FALSE(r.elastic.valid);
  EXPECT_TRUE(r.at_measured_torques.empty());
}

}  // namespace
}  // namespace cablessail::engine::prototype

namespace cablessail::engine::prototype {
namespace {

TEST(PrototypeCompare, CancelsWhenProgressSaysStop) {
  EXPECT_THROW(RunPrototypeCompare(RodSpec(), [](double) { return false; }), Cancelled);
}

}  // namespace
}  // namespace cablessail::engine::prototype
