// Motor simulation (thesis §5.5): open-loop check, control modes, energy balance, step
// convergence, friction stick/slip against hand solutions, limits, validation, cancellation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/motor/motor_sim.hpp"

namespace m = cablessail::engine::motor;
using cablessail::engine::Cancelled;
using cablessail::engine::FieldErrors;

namespace {

constexpr double kCableTensionN = 85.0;

m::MotorRunSpec PositionSpec() {
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kPosition;
  s.setpoint.position_rad = 2.4711;
  return s;
}

double RelDiff(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}

// ∫ Tl dθ for a polynomial load with η = 1.
double PolyAntiderivative(const std::vector<double>& c, double x) {
  double acc = 0.0;
  for (size_t k = 0; k < c.size(); ++k)
    acc += c[k] * std::pow(x, static_cast<double>(k + 1)) / (k + 1);
  return acc;
}

bool HasPath(const FieldErrors& e, const std::string& path) {
  for (const auto& x : e)
    if (x.path == path) return true;
  return false;
}

}  // namespace

TEST(MotorSim, OpenLoopClosedFormFor85N) {
  const m::MotorParams motor = m::OdriveD6374();
  const m::WinchParams winch = m::ThesisWinch();
  const double torque = kCableTensionN * winch.radius_m;      // Eq 5.45
  const double iq = torque / motor.torque_constant_nm_per_a;  // Eq 5.44
  const double vq = iq * motor.resistance_ohm;                // Eq 5.43 at rest
  EXPECT_NEAR(torque, 0.53975, 1e-12);
  EXPECT_NEAR(iq, 9.7900, 5e-5);
  EXPECT_NEAR(vq, 0.4308, 5e-5);

  // The thesis' ideal motor at that voltage settles where KT·iq = Tl and ω = 0.
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kVoltage;
  s.ideal_motor = true;
  s.setpoint.voltage_q_v = vq;
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  EXPECT_NEAR(r.summary.final_iq_a, iq, 1e-9);
  EXPECT_NEAR(r.summary.final_load_torque_nm, torque, 1e-10);
  EXPECT_NEAR(r.summary.final_velocity_rad_s, 0.0, 1e-9);
  EXPECT_LT(r.summary.energy.balance_relative, 1e-6);
}

TEST(MotorSim, PositionModeHoldsSetPointWithoutSteadyStateError) {
  const m::MotorRunResult r = m::RunMotor(PositionSpec());
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  EXPECT_LT(std::abs(r.summary.final_position_error_rad), 1e-6);
  EXPECT_NEAR(r.summary.final_velocity_rad_s, 0.0, 1e-9);
  ASSERT_TRUE(r.summary.settling_time_s.has_value());
  EXPECT_GT(*r.summary.settling_time_s, 1.0);  // the ωn = 2 rad/s filter takes seconds
  EXPECT_LT(*r.summary.settling_time_s, 6.0);
  // At rest the friction holds the rest of the torque: |Te − Tl| < Bs,max.
  EXPECT_LT(std::abs(r.summary.final_torque_nm - r.summary.final_load_torque_nm), 0.0687);
  EXPECT_TRUE(r.summary.stability.computed);
  EXPECT_TRUE(r.summary.stability.stable);
  // Series: t = 0, 0.01, …, 15 with the cable tension = Tl / radius.
  ASSERT_EQ(r.series.size(), 1501u);
  EXPECT_DOUBLE_EQ(r.series.back().t_s, 15.0);
  EXPECT_NEAR(r.series[700].t_s, 7.0, 1e-12);
  const m::MotorSample& last = r.series.back();
  EXPECT_NEAR(last.cable_tension_n, last.load_torque_nm / 0.00635, 1e-12);
  EXPECT_NEAR(last.loss_power_w, 1.5 * 0.044 * (last.id_a * last.id_a + last.iq_a * last.iq_a),
              1e-12);
}

TEST(MotorSim, TorqueModeEndsInsideTheFrictionBand) {
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kTorque;
  s.setpoint.current_a = 9.79;
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  const double kt = s.motor.torque_constant_nm_per_a;
  const double tl = r.summary.final_load_torque_nm;
  EXPECT_NEAR(r.summary.final_iq_a, 9.79, 1e-6);
  EXPECT_LE(std::abs(tl - kt * r.summary.final_iq_a), s.motor.friction.static_max_nm);
  EXPECT_TRUE(r.summary.stuck_at_end);
  // Load polynomial evaluated at the final position agrees with the reported load torque.
  const double p = r.summary.final_position_rad;
  EXPECT_NEAR(tl, 0.0037 * p * p * p - 0.0414 * p * p + 0.2985 * p - 1.4047e-4, 1e-12);
}

TEST(MotorSim, EnergyBalanceInEveryMode) {
  std::vector<m::MotorRunSpec> specs;
  specs.push_back(PositionSpec());
  m::MotorRunSpec t;
  t.mode = m::MotorMode::kTorque;
  t.setpoint.current_a = 9.79;
  specs.push_back(t);
  m::MotorRunSpec v;
  v.mode = m::MotorMode::kVoltage;
  v.setpoint.voltage_q_v = 0.4308;
  specs.push_back(v);
  m::MotorRunSpec d = PositionSpec();
  d.controller.timing = m::ControlTiming::kOdriveDiscrete;
  specs.push_back(d);
  for (const auto& s : specs) {
    const m::MotorRunResult r = m::RunMotor(s);
    ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
    const m::MotorEnergy& e = r.summary.energy;
    const double accounted =
        e.copper_loss_j + e.magnetic_change_j + e.friction_j + e.load_work_j + e.kinetic_change_j;
    EXPECT_LT(RelDiff(e.input_j, accounted), 1e-6) << r.summary_text;
    EXPECT_LT(RelDiff(e.mechanical_j, e.friction_j + e.load_work_j + e.kinetic_change_j), 1e-6);
    // Independent check of the load work: ∫Tl dθ from the polynomial's antiderivative.
    const double exact = PolyAntiderivative(s.load.torque_poly_nm, r.summary.final_position_rad) -
                         PolyAntiderivative(s.load.torque_poly_nm, s.initial_position_rad);
    EXPECT_LT(RelDiff(e.load_work_j, exact), 1e-6) << r.summary_text;
    EXPECT_GT(e.input_j, 0.0);
  }
}

TEST(MotorSim, HalvingTheStepChangesResultsByLessThan1e4) {
  for (m::MotorMode mode : {m::MotorMode::kPosition, m::MotorMode::kTorque}) {
    m::MotorRunSpec a = PositionSpec();
    a.mode = mode;
    a.setpoint.current_a = 9.79;
    a.integrator.max_step_s = 2e-4;
    m::MotorRunSpec b = a;
    b.integrator.max_step_s = 1e-4;
    const m::MotorRunResult ra = m::RunMotor(a);
    const m::MotorRunResult rb = m::RunMotor(b);
    ASSERT_TRUE(ra.verdict.converged && rb.verdict.converged);
    EXPECT_LT(RelDiff(ra.summary.final_position_rad, rb.summary.final_position_rad), 1e-4);
    EXPECT_LT(RelDiff(ra.summary.final_iq_a, rb.summary.final_iq_a), 1e-4);
    EXPECT_LT(RelDiff(ra.summary.peak_current_a, rb.summary.peak_current_a), 1e-4);
    EXPECT_LT(RelDiff(ra.summary.peak_mech_power_w, rb.summary.peak_mech_power_w), 1e-4);
    EXPECT_LT(RelDiff(ra.summary.energy.input_j, rb.summary.energy.input_j), 1e-4);
    EXPECT_LT(RelDiff(ra.summary.energy.copper_loss_j, rb.summary.energy.copper_loss_j), 1e-4);
    // Mid-run samples agree too.
    EXPECT_LT(RelDiff(ra.series[100].position_rad, rb.series[100].position_rad), 1e-4);
    EXPECT_LT(RelDiff(ra.series[100].iq_a, rb.series[100].iq_a), 1e-4);
    // The default adaptive run agrees with the forced small steps.
    m::MotorRunSpec c = a;
    c.integrator = m::IntegratorOptions{};
    const m::MotorRunResult rc = m::RunMotor(c);
    EXPECT_LT(RelDiff(rc.summary.final_position_rad, rb.summary.final_position_rad), 1e-4);
    EXPECT_LT(RelDiff(rc.summary.energy.input_j, rb.summary.energy.input_j), 1e-4);
  }
}

// Hand-solved friction cases: the electrical side is switched off (KT → 1e-9, iq_ref = 0) so the
// rotor obeys J·dω/dt = −Tl − Bv·ω − Bc·sign(ω) with a constant load torque Tl = c0.
namespace {

m::MotorRunSpec CoastSpec(double load_nm, double omega0, double inertia) {
  m::MotorRunSpec s;
  s.motor.torque_constant_nm_per_a = 1e-9;
  s.motor.rotor_inertia_kg_m2 = inertia;
  s.winch.inertia_kg_m2 = 0.0;
  s.mode = m::MotorMode::kTorque;
  s.setpoint.current_a = 0.0;
  s.load.torque_poly_nm = {load_nm};
  s.load.cable = false;  // a constant shaft torque of either sign, not a cable
  s.initial_velocity_rad_s = omega0;
  s.duration_s = 2.0;
  s.output_dt_s = 0.01;
  return s;
}

}  // namespace

TEST(MotorSim, FrictionCoastsToAStopAndSticks) {
  const double j = 0.01, w0 = 2.0, c0 = 0.03;  // |c0| < Bs,max: stays stuck once stopped
  const m::MotorRunSpec s = CoastSpec(c0, w0, j);
  const double bv = s.motor.friction.viscous_nm_s, bc = s.motor.friction.coulomb_nm;
  const double a = (c0 + bc) / bv, tau = j / bv;
  const double t_stop = tau * std::log((w0 + a) / a);
  const double theta_stop = (w0 + a) * tau * (1.0 - std::exp(-t_stop / tau)) - a * t_stop;
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  EXPECT_EQ(r.summary.stick_events, 1);
  EXPECT_EQ(r.summary.breakaway_events, 0);
  EXPECT_TRUE(r.summary.stuck_at_end);
  EXPECT_NEAR(r.summary.final_position_rad, theta_stop, 1e-9 * theta_stop);
  EXPECT_EQ(r.summary.final_velocity_rad_s, 0.0);
  // Samples before the stop move, samples after it are stuck with ω exactly 0.
  for (const m::MotorSample& x : r.series) {
    if (x.t_s > t_stop + 1e-9) {
      EXPECT_TRUE(x.stuck);
      EXPECT_EQ(x.velocity_rad_s, 0.0);
      EXPECT_NEAR(x.friction_torque_nm, -c0, 1e-8);  // friction holds the load
    } else if (x.t_s < t_stop - 1e-9) {
      EXPECT_FALSE(x.stuck);
      const double w = (w0 + a) * std::exp(-x.t_s / tau) - a;
      EXPECT_NEAR(x.velocity_rad_s, w, 1e-9);
    }
  }
  EXPECT_LT(r.summary.energy.balance_relative, 1e-6);
}

TEST(MotorSim, FrictionReversesWhenTheLoadExceedsBreakaway) {
  const double j = 0.01, w0 = 2.0, c0 = 0.08;  // |c0| > Bs,max: breaks away backwards
  const m::MotorRunSpec s = CoastSpec(c0, w0, j);
  const double bv = s.motor.friction.viscous_nm_s, bc = s.motor.friction.coulomb_nm;
  const double tau = j / bv;
  const double a1 = (c0 + bc) / bv;
  const double t_stop = tau * std::log((w0 + a1) / a1);
  const double theta_stop = (w0 + a1) * tau * (1.0 - std::exp(-t_stop / tau)) - a1 * t_stop;
  // Backwards: J·dω/dt = −c0 + Bc − Bv·ω, ω(t*) = 0.
  const double a2 = (c0 - bc) / bv;
  const double dt = s.duration_s - t_stop;
  const double w_end = -a2 * (1.0 - std::exp(-dt / tau));
  const double theta_end = theta_stop - a2 * (dt - tau * (1.0 - std::exp(-dt / tau)));
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  EXPECT_EQ(r.summary.stick_events, 0);
  EXPECT_EQ(r.summary.breakaway_events, 1);
  EXPECT_NEAR(r.summary.final_velocity_rad_s, w_end, 1e-9 * std::abs(w_end));
  EXPECT_NEAR(r.summary.final_position_rad, theta_end, 1e-8 * std::abs(theta_end) + 1e-10);
}

TEST(MotorSim, FrictionNeverBreaksAwayBelowStaticLimit) {
  // At rest with a load just under Bs,max the rotor must not creep at all.
  m::MotorRunSpec s = CoastSpec(0.0686, 0.0, 1e-4);
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged);
  EXPECT_EQ(r.summary.final_position_rad, 0.0);
  EXPECT_EQ(r.summary.breakaway_events, 0);
  // Just over it breaks away at t = 0 and runs backwards.
  s.load.torque_poly_nm = {0.0688};
  const m::MotorRunResult r2 = m::RunMotor(s);
  EXPECT_LT(r2.summary.final_position_rad, 0.0);
  EXPECT_LT(r2.summary.final_velocity_rad_s, 0.0);
}

TEST(MotorSim, HardwareLimitsReportWhatIsExceeded) {
  const m::MotorRunResult r = m::RunMotor(PositionSpec());
  ASSERT_EQ(r.limits.size(), 4u);
  const m::LimitCheck& cur = r.limits[0];
  EXPECT_EQ(cur.name, "safe_current");
  EXPECT_TRUE(cur.exceeded);  // ~10.9 A to hold 85 N against friction: above the 7 A rating
  EXPECT_GT(cur.peak, 10.0);
  EXPECT_NEAR(cur.excess, cur.peak - 7.0, 1e-12);
  EXPECT_GT(cur.first_exceeded_s, 0.0);
  EXPECT_GT(cur.time_exceeded_s, 10.0);
  for (size_t i = 1; i < r.limits.size(); ++i)
    EXPECT_FALSE(r.limits[i].exceeded) << r.limits[i].name;
  EXPECT_NE(r.summary_text.find("safe_current"), std::string::npos);

  m::MotorRunSpec small;
  small.mode = m::MotorMode::kTorque;
  small.setpoint.current_a = 5.0;
  const m::MotorRunResult r2 = m::RunMotor(small);
  for (const auto& c : r2.limits) EXPECT_FALSE(c.exceeded) << c.name;
}

TEST(MotorSim, ThePrintedWinchInertiaMakesThePositionLoopUnstable) {
  m::MotorRunSpec s = PositionSpec();
  s.winch.inertia_kg_m2 = m::kThesisPrintedWinchInertiaKgM2;
  const m::MotorRunResult r = m::RunMotor(s);
  EXPECT_TRUE(r.summary.stability.computed);
  EXPECT_FALSE(r.summary.stability.stable);
  EXPECT_GT(r.summary.stability.max_real_part_per_s, 0.0);
  EXPECT_GT(std::abs(r.summary.final_position_error_rad), 0.1);
  EXPECT_NEAR(r.summary.peak_current_a, 70.0, 0.1);  // rides the current limit
  EXPECT_GE(r.warnings.size(), 2u);
  for (const auto& x : r.series) ASSERT_TRUE(std::isfinite(x.position_rad));
  // With the inertia from the geometry the same loop is stable.
  EXPECT_TRUE(m::RunMotor(PositionSpec()).summary.stability.stable);
}

TEST(MotorSim, DiscreteOdriveLoopTracksTheContinuousOne) {
  m::MotorRunSpec d = PositionSpec();
  d.controller.timing = m::ControlTiming::kOdriveDiscrete;
  const m::MotorRunResult rd = m::RunMotor(d);
  const m::MotorRunResult rc = m::RunMotor(PositionSpec());
  ASSERT_TRUE(rd.verdict.converged) << rd.verdict.message;
  EXPECT_LT(std::abs(rd.summary.final_position_error_rad), 1e-6);
  EXPECT_LT(std::abs(rd.series[100].position_rad - rc.series[100].position_rad), 1e-3);
  EXPECT_LT(RelDiff(rd.summary.peak_current_a, rc.summary.peak_current_a), 1e-2);
}

TEST(MotorSim, CableStretchScalesTheLoadPosition) {
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kVoltage;
  s.ideal_motor = true;
  s.setpoint.voltage_q_v = 0.4308;
  const m::MotorRunResult r1 = m::RunMotor(s);
  s.load.cable_stretch_ratio = 0.5;
  const m::MotorRunResult r2 = m::RunMotor(s);
  // Same equilibrium cable position η·θ, so the motor turns twice as far.
  EXPECT_NEAR(0.5 * r2.summary.final_position_rad, r1.summary.final_position_rad, 1e-8);
  EXPECT_NEAR(r2.summary.final_load_torque_nm, r1.summary.final_load_torque_nm, 1e-10);
}

TEST(MotorSim, CallableLoadAndTipDeflection) {
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kTorque;
  s.setpoint.current_a = 5.0;
  s.load.torque_fn_nm = [](double x) { return 0.1 * x; };
  s.load.tip_deflection_poly_m = {0.0, 2.0};
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged);
  EXPECT_NEAR(r.summary.final_load_torque_nm, 0.1 * r.summary.final_position_rad, 1e-12);
  ASSERT_TRUE(r.series.back().tip_deflection_m.has_value());
  EXPECT_NEAR(*r.series.back().tip_deflection_m, 2.0 * r.series.back().load_torque_nm, 1e-12);
}

TEST(MotorSim, BadInputGivesFieldErrors) {
  m::MotorRunSpec s = PositionSpec();
  s.motor.rotor_inertia_kg_m2 = -1e-4;
  s.mode = static_cast<m::MotorMode>(7);
  s.duration_s = 0.0;
  const FieldErrors e = s.Validate();
  EXPECT_TRUE(HasPath(e, "/motor/rotor_inertia_kg_m2"));
  EXPECT_TRUE(HasPath(e, "/mode"));
  EXPECT_TRUE(HasPath(e, "/duration_s"));
  for (const auto& x : e) EXPECT_FALSE(x.message.empty());
  FieldErrors out;
  const m::MotorRunResult r = m::RunMotor(s, {}, &out);
  EXPECT_FALSE(r.verdict.converged);
  EXPECT_TRUE(r.series.empty());
  EXPECT_EQ(out.size(), e.size());
  EXPECT_FALSE(m::ParseMotorMode("speed").has_value());
  EXPECT_EQ(m::ParseMotorMode("torque"), m::MotorMode::kTorque);
  m::MotorRunSpec ideal = PositionSpec();
  ideal.ideal_motor = true;
  EXPECT_TRUE(HasPath(ideal.Validate(), "/ideal_motor"));
  m::MotorRunSpec noload = PositionSpec();
  noload.load.torque_poly_nm.clear();
  EXPECT_TRUE(HasPath(noload.Validate(), "/load/torque_poly_nm"));
  EXPECT_TRUE(PositionSpec().Validate().empty());
}

TEST(MotorSim, ProgressAndCancellation) {
  std::vector<double> seen;
  const m::MotorRunResult r = m::RunMotor(PositionSpec(), [&](double f) {
    seen.push_back(f);
    return true;
  });
  ASSERT_FALSE(seen.empty());
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);
  EXPECT_THROW(m::RunMotor(PositionSpec(), [](double f) { return f < 0.5; }), Cancelled);
}

TEST(MotorSim, NonFiniteLoadIsAFailureNotANaN) {
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kTorque;
  s.setpoint.current_a = 5.0;
  s.load.torque_fn_nm = [](double x) { return x > 1.0 ? std::nan("") : 0.01 * x; };
  const m::MotorRunResult r = m::RunMotor(s);
  EXPECT_FALSE(r.verdict.converged);
  EXPECT_FALSE(r.verdict.message.empty());
  EXPECT_TRUE(std::isfinite(r.summary.final_position_rad));
  EXPECT_TRUE(std::isfinite(r.summary.final_iq_a));
  EXPECT_TRUE(std::isfinite(r.summary.energy.input_j));
  EXPECT_LE(r.summary.final_position_rad, 1.0);
  for (const auto& x : r.series) ASSERT_TRUE(std::isfinite(x.load_torque_nm));
  EXPECT_NE(r.summary_text.find("FAILED"), std::string::npos);
  // Not finite from the start.
  s.load.torque_fn_nm = [](double) { return std::nan(""); };
  const m::MotorRunResult r0 = m::RunMotor(s);
  EXPECT_FALSE(r0.verdict.converged);
  EXPECT_TRUE(r0.series.empty());
}

TEST(MotorSim, ControllerLimitsAreRespected) {
  // Velocity limit on the position loop's velocity reference.
  m::MotorRunSpec v = PositionSpec();
  v.controller.velocity_limit_rad_s = 0.5;
  const m::MotorRunResult rv = m::RunMotor(v);
  ASSERT_TRUE(rv.verdict.converged);
  EXPECT_LT(rv.summary.peak_velocity_rad_s, 0.5 * 1.02);
  // The velocity PI lags a rising load (ramp disturbance: error ≈ load rate / Ki), so the speed
  // stays somewhat under the reference limit; unlimited, the filter alone drives it to ~1.8 rad/s.
  EXPECT_GT(rv.summary.peak_velocity_rad_s, 0.3);
  EXPECT_GT(m::RunMotor(PositionSpec()).summary.peak_velocity_rad_s, 1.0);
  // 8 A cannot hold 85 N against friction (needs ~10.9 A): the run says so by its error.
  m::MotorRunSpec c = PositionSpec();
  c.controller.current_limit_a = 8.0;
  const m::MotorRunResult rc = m::RunMotor(c);
  ASSERT_TRUE(rc.verdict.converged);
  EXPECT_LT(rc.summary.peak_iq_a, 8.0 * 1.05);
  EXPECT_GT(rc.summary.final_position_error_rad, 0.1);
  EXPECT_FALSE(rc.summary.settling_time_s.has_value());
  // Voltage limit in voltage mode: the set point is scaled down and a warning says so.
  m::MotorRunSpec u;
  u.mode = m::MotorMode::kVoltage;
  u.setpoint.voltage_q_v = 0.4308;
  u.controller.voltage_limit_v = 0.2;
  const m::MotorRunResult ru = m::RunMotor(u);
  ASSERT_TRUE(ru.verdict.converged);
  EXPECT_NEAR(ru.series.back().vq_v, 0.2, 1e-12);
  EXPECT_FALSE(ru.warnings.empty());
}

TEST(MotorSim, OdriveFirmwareCurrentGainsAlsoHoldTheSetPoint) {
  m::MotorRunSpec s = PositionSpec();
  s.controller.current_d = m::CurrentPiOdriveRule(0.044, 23.77e-6, 1000.0);
  s.controller.current_q = s.controller.current_d;
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged);
  EXPECT_LT(std::abs(r.summary.final_position_error_rad), 1e-6);
  EXPECT_TRUE(r.summary.stability.stable);
}

TEST(MotorSim, BreakawayFromRestAtTheHandSolvedTime) {
  // Stuck rotor (ω = 0, so no back-EMF and no dq coupling), no load, torque mode step to Ir.
  // The current loop is then exactly linear: I/Ir = (Kp s + Ki)/(L (s + a)²), a = ωn, Ki = L a²,
  //   iq(t) = Ir·[1 − e^(−at)(1 + a t) + (Kp/L) t e^(−at)].
  // Breakaway when KT·iq(t) reaches Bs,max; solved here by bisection on that closed form.
  m::MotorRunSpec s;
  s.mode = m::MotorMode::kTorque;
  s.load.torque_poly_nm = {0.0};
  s.setpoint.current_a = 2.0;  // KT·2 A = 0.110 N·m > Bs,max
  s.duration_s = 0.02;
  s.output_dt_s = 0.001;
  const m::MotorParams& mo = s.motor;
  const double kp = s.controller.current_q.kp, ki = s.controller.current_q.ki;
  const double l = mo.inductance_q_h, a = std::sqrt(ki / l), kt = mo.torque_constant_nm_per_a;
  ASSERT_NEAR((kp + mo.resistance_ohm) / (2.0 * l * a), 1.0, 1e-9);  // critically damped
  auto iq = [&](double t) {
    return s.setpoint.current_a *
           (1.0 - std::exp(-a * t) * (1.0 + a * t) + kp / l * t * std::exp(-a * t));
  };
  double lo = 0.0, hi = 0.01;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (kt * iq(mid) < mo.friction.static_max_nm ? lo : hi) = mid;
  }
  const double t_break = 0.5 * (lo + hi);
  const m::MotorRunResult r = m::RunMotor(s);
  ASSERT_TRUE(r.verdict.converged);
  ASSERT_GE(r.friction_events.size(), 1u);
  EXPECT_EQ(r.friction_events[0].kind, m::FrictionEvent::Kind::kBreakaway);
  EXPECT_NEAR(r.friction_events[0].t_s, t_break, 1e-9 * t_break + 1e-12);
  EXPECT_NEAR(r.friction_events[0].net_torque_nm, mo.friction.static_max_nm, 1e-10);
  EXPECT_EQ(r.friction_events[0].position_rad, 0.0);
  // Before the breakaway the rotor has not moved; afterwards it turns forward.
  for (const m::MotorSample& x : r.series) {
    if (x.t_s < t_break) {
      EXPECT_EQ(x.position_rad, 0.0) << x.t_s;
      EXPECT_TRUE(x.stuck);
    } else {
      EXPECT_GT(x.position_rad, 0.0) << x.t_s;
    }
  }
}
