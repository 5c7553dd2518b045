// Thesis closed-form numbers for the ODrive D6374 motor parameters and controller design
// (§5.3–5.5).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/motor/controller_design.hpp"
#include "engine/motor/motor_params.hpp"

namespace m = cablessail::engine::motor;

TEST(MotorDesign, TorqueConstantFromKvEq51) {
  const double kt = m::TorqueConstantFromKv(150.0);
  EXPECT_NEAR(kt, 0.0551, 5e-5);  // thesis Table 5.3 prints 0.0551
  EXPECT_NEAR(kt, 0.0551328895, 1e-9);
  const m::MotorParams motor = m::OdriveD6374();
  EXPECT_DOUBLE_EQ(motor.torque_constant_nm_per_a, kt);
  EXPECT_DOUBLE_EQ(motor.resistance_ohm, 0.044);
  EXPECT_DOUBLE_EQ(m::OdriveD6374(m::ResistanceSource::kDatasheet).resistance_ohm, 0.039);
  // Amplitude-invariant dq: back-EMF constant (2/3)KT equals 1/(√3·KV in rad/s per V) (Eq 5.43).
  const double kv_rad = 150.0 * 2.0 * m::kPi / 60.0;
  EXPECT_NEAR(motor.BackEmfConstantVSPerRad(), 1.0 / (std::sqrt(3.0) * kv_rad), 1e-15);
  EXPECT_FALSE(motor.provenance.empty());
  EXPECT_TRUE(motor.Validate().empty());
}

TEST(MotorDesign, CurrentPiThesisDesignAt1000RadPerS) {
  const m::MotorParams motor = m::OdriveD6374();
  const m::GainDesign d =
      m::CurrentPiCriticallyDamped3dB(motor.resistance_ohm, motor.inductance_q_h, 1000.0);
  ASSERT_TRUE(d.verdict.converged) << d.verdict.message;
  EXPECT_NEAR(d.gains.kp, 0.019672, 5e-7);
  EXPECT_NEAR(d.gains.ki, 42.639167, 5e-7);
  // The design really is ζ = 1 and −3 dB at 1000 rad/s.
  const double l = motor.inductance_q_h, r = motor.resistance_ohm, w = 1000.0;
  EXPECT_NEAR((d.gains.kp + r) / (2.0 * l * d.natural_frequency_rad_s), 1.0, 1e-12);
  const double num = std::pow(d.gains.kp * w, 2) + d.gains.ki * d.gains.ki;
  const double den = std::pow(d.gains.ki - l * w * w, 2) + std::pow((d.gains.kp + r) * w, 2);
  EXPECT_NEAR(num / den, 0.5, 1e-12);
}

TEST(MotorDesign, CurrentPiOdriveRuleAndTooLowBandwidth) {
  const m::PiGains g = m::CurrentPiOdriveRule(0.044, 23.77e-6, 1000.0);
  EXPECT_DOUBLE_EQ(g.kp, 23.77e-3);
  EXPECT_DOUBLE_EQ(g.ki, 44.0);
  // Far below R/L the plant is faster than the requested bandwidth: no ζ = 1 design with Kp ≥ 0.
  const m::GainDesign d = m::CurrentPiCriticallyDamped3dB(0.044, 23.77e-6, 10.0);
  EXPECT_FALSE(d.verdict.converged);
  EXPECT_FALSE(d.verdict.message.empty());
}

TEST(MotorDesign, OdriveUnitConversions) {
  const double kt = m::TorqueConstantFromKv(150.0);
  EXPECT_DOUBLE_EQ(m::PositionGainFromOdrive(35.0), 35.0);
  EXPECT_NEAR(m::VelocityGainFromOdrive(0.4, kt), 1.1547, 5e-5);
  EXPECT_NEAR(m::VelocityIntegratorGainFromOdrive(4.0, kt), 11.547, 5e-4);
  const m::ControllerParams c = m::ThesisController(m::OdriveD6374());
  EXPECT_NEAR(c.velocity_kp_a_per_rad_s, 1.1547, 5e-5);
  EXPECT_NEAR(c.velocity_ki_a_per_rad, 11.5470, 5e-4);
  EXPECT_TRUE(c.Validate().empty());
}

TEST(MotorDesign, InputFilterBothBandwidthDefinitions) {
  const m::PiGains n = m::InputFilterGains(2.0, m::FilterBandwidth::kNaturalFrequency);
  EXPECT_DOUBLE_EQ(n.kp, 4.0);
  EXPECT_DOUBLE_EQ(n.ki, 4.0);
  const m::PiGains t = m::InputFilterGains(2.0, m::FilterBandwidth::kMinus3dB);
  EXPECT_NEAR(t.kp, 6.2151, 5e-5);
  EXPECT_NEAR(t.ki, 9.6569, 5e-5);
  // −3 dB check of Eq 5.49.
  const double w = 2.0;
  const double mag2 = t.ki * t.ki / (std::pow(t.ki - w * w, 2) + std::pow(t.kp * w, 2));
  EXPECT_NEAR(mag2, 0.5, 1e-12);
}

TEST(MotorDesign, WinchInertiaFromGeometryNotThePrintedSlip) {
  const m::WinchParams w = m::ThesisWinch();
  EXPECT_DOUBLE_EQ(w.radius_m, 0.00635);
  EXPECT_TRUE(w.InertiaFromGeometry());
  // Solid cylinder 12.91 g at 0.25 in: ½·m·r² = 2.603e-7 kg·m² — the order of 0.66 kg·mm², not 0.66
  // kg·m².
  EXPECT_NEAR(w.InertiaKgM2(), 0.5 * 0.01291 * 0.00635 * 0.00635, 1e-18);
  EXPECT_LT(w.InertiaKgM2(), 1e-5);
  m::WinchParams printed = w;
  printed.inertia_kg_m2 = m::kThesisPrintedWinchInertiaKgM2;
  EXPECT_DOUBLE_EQ(printed.InertiaKgM2(), 0.66164);
  EXPECT_TRUE(printed.Validate().empty());
}

TEST(MotorDesign, ValidateNamesFieldAndRule) {
  m::MotorParams motor = m::OdriveD6374();
  motor.rotor_inertia_kg_m2 = -1.0;
  motor.friction.static_max_nm = 0.01;  // below Coulomb
  const auto e = motor.Validate();
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].path, "/rotor_inertia_kg_m2");
  EXPECT_EQ(e[0].message, "must be > 0");
  EXPECT_EQ(e[1].path, "/friction/static_max_nm");
  m::WinchParams w;
  w.radius_m = 0.0;
  ASSERT_FALSE(w.Validate().empty());
  EXPECT_EQ(w.Validate()[0].path, "/radius_m");
  m::ControllerParams c = m::ThesisController(m::OdriveD6374());
  c.current_limit_a = 0.0;
  ASSERT_EQ(c.Validate().size(), 1u);
  EXPECT_EQ(c.Validate()[0].path, "/current_limit_a");
}
